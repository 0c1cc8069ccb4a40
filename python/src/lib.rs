//! Python bindings of `hmd-runtime`: lines, 3C chains, OPW arms ([`opw`]), and the
//! closed-form inverse and forward kinematics on the hyper-state over NumPy arrays of any
//! batch shape; robot files through the root package's `hmd::files` (`load_robot`).
//!
//! Array layouts (DESIGN.md), K = order + 1 Taylor coefficients:
//! - a target (dual tensor): `[..., 3, 3, 2, K]` (row, column, re/du, coefficient);
//! - joints of one branch: `[..., 3, 2, K]` (joint, re = angle / du = translation, coefficient);
//! - IK output: joints `[..., 2, 3, 2, K]` (branch 0 the paper's primary solution) and
//!   status `[..., 2]` (`uint32`, DESIGN.md bits);
//! - OPW arms: joints `[..., 6, 2, K]`, IK output joints `[..., 8, 6, 2, K]` and status
//!   `[..., 8]` (branch slots of `hmd_runtime::OpwArm`);
//! - pose derivatives: `[..., K, 4, 4]` (`g, g', g'', ...`, homogeneous matrices).
//!
//! Every loop runs over flat contiguous `f64` buffers with the GIL released (taken back
//! every [`CHUNK`] targets to check for Ctrl-C).

#![warn(missing_docs)]

use std::borrow::Cow;
use std::time::Instant;

use hmd_runtime::nalgebra::Matrix4;
use hmd_runtime::{Chain3C, DualTensor, Hmd, HyperState, Line, Status, TargetError, MAX_ORDER};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyTuple, PyType};

/// Calls `$f::<K>($args)` with the literal `K = $k` for `$k` in `1..=MAX_ORDER + 1`.
macro_rules! with_k {
    ($k:expr, $f:ident($($arg:expr),* $(,)?)) => {
        match $k {
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            7 => $f::<7>($($arg),*),
            8 => $f::<8>($($arg),*),
            9 => $f::<9>($($arg),*),
            10 => $f::<10>($($arg),*),
            11 => $f::<11>($($arg),*),
            k => unreachable!("K = {k} was checked against MAX_ORDER before dispatch"),
        }
    };
}

mod opw;

/// A 3-vector as a Python tuple.
type Vec3 = (f64, f64, f64);

fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// A real array as `float64`: used as is when it already is one, converted (a copy)
/// from other real dtypes (float16/32, integers), refused for anything else.
fn f64_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        value_error(format!(
            "{name} must be an array of real numbers: {}",
            e.value(obj.py())
        ))
    })?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let dtype = dtype.str()?;
        return Err(value_error(format!(
            "{name} must be an array of real numbers (float64; float32 and integer arrays are \
             converted to float64), got dtype {dtype}"
        )));
    }
    let arr = arr.call_method1("astype", ("float64",))?;
    Ok(arr.cast_into::<PyArrayDyn<f64>>()?)
}

/// A shared borrow of the array (numpy's borrow checking), an error instead of a panic
/// when Rust code elsewhere holds it mutably.
fn readonly<'py>(
    arr: &Bound<'py, PyArrayDyn<f64>>,
) -> PyResult<numpy::PyReadonlyArrayDyn<'py, f64>> {
    arr.try_readonly()
        .map_err(|e| value_error(format!("cannot read the array: {e}")))
}

/// The array's data in C order: borrowed when contiguous, else copied once.
fn c_order_data<'a>(arr: &'a numpy::PyReadonlyArrayDyn<'_, f64>) -> Cow<'a, [f64]> {
    // `as_slice` also accepts Fortran-contiguous arrays, whose memory order is not C order.
    match arr.as_slice() {
        Ok(s) if arr.is_c_contiguous() => Cow::Borrowed(s),
        _ => Cow::Owned(arr.as_array().iter().copied().collect()),
    }
}

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [x] => format!("({x},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `name[i, j, ...]` for flat index `i` over the leading (batch) shape.
fn batch_index(name: &str, batch: &[usize], mut i: usize) -> String {
    if batch.is_empty() {
        return name.to_string();
    }
    let mut idx = vec![0; batch.len()];
    for (d, &n) in batch.iter().enumerate().rev() {
        idx[d] = i % n;
        i /= n;
    }
    format!(
        "{name}[{}]",
        idx.iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// Splits `shape` into batch shape and the trailing `tail` (with `None` for the
/// coefficient axis, which is returned), or explains what is wrong.
fn split_shape(
    name: &str,
    shape: &[usize],
    tail: &[Option<usize>],
    layout: &str,
) -> PyResult<(Vec<usize>, usize)> {
    let bad = || {
        value_error(format!(
            "{name} must have shape {layout}, got {}",
            shape_str(shape)
        ))
    };
    if shape.len() < tail.len() {
        return Err(bad());
    }
    let (batch, last) = shape.split_at(shape.len() - tail.len());
    let mut k = 0;
    for (&n, t) in last.iter().zip(tail) {
        match t {
            Some(m) if n != *m => return Err(bad()),
            Some(_) => {}
            None => k = n,
        }
    }
    Ok((batch.to_vec(), k))
}

/// Checks a number of coefficients K against the supported orders.
fn check_k(name: &str, k: usize) -> PyResult<()> {
    if k == 0 {
        return Err(value_error(format!(
            "{name} has no coefficients (K = 0): K = order + 1 must be 1 to {}",
            MAX_ORDER + 1
        )));
    }
    if k > MAX_ORDER + 1 {
        return Err(value_error(format!(
            "order {} is not supported: orders 0 to {MAX_ORDER} ({name} has K = {k} coefficients, K = order + 1)",
            k - 1
        )));
    }
    Ok(())
}

/// The batch shape, the number of coefficients `kin` of `targets [..., 3, 3, 2, kin]` and
/// the number `k` to solve for (`order + 1`, default `kin`), or why they do not fit.
fn target_order(
    arr: &Bound<'_, PyArrayDyn<f64>>,
    order: Option<i64>,
) -> PyResult<(Vec<usize>, usize, usize)> {
    let (batch, kin) = split_shape(
        "targets",
        arr.shape(),
        &[Some(3), Some(3), Some(2), None],
        "(..., 3, 3, 2, K) (row, column, re/du, coefficient)",
    )?;
    let k = match order {
        None => {
            check_k("targets", kin)?;
            kin
        }
        Some(o) if o < 0 || o > MAX_ORDER as i64 => {
            return Err(value_error(format!(
                "order {o} is not supported: orders 0 to {MAX_ORDER}"
            )))
        }
        Some(o) => {
            let k = o as usize + 1;
            if k > kin {
                return Err(value_error(format!(
                    "order {o} needs {k} coefficients in the last axis of targets, got {kin}"
                )));
            }
            k
        }
    };
    Ok((batch, kin, k))
}

/// The HMD number at `flat[0..2 kin]`, laid out `[re[0..kin], du[0..kin]]`, truncated to K.
fn read_hmd<const K: usize>(flat: &[f64], kin: usize) -> Hmd<f64, K> {
    let mut re = [0.0; K];
    let mut du = [0.0; K];
    re.copy_from_slice(&flat[..K]);
    du.copy_from_slice(&flat[kin..kin + K]);
    Hmd::from_coefficients(re, du)
}

fn write_hmd<const K: usize>(h: &Hmd<f64, K>, out: &mut [f64]) {
    out[..K].copy_from_slice(&h.re.c);
    out[K..2 * K].copy_from_slice(&h.du.c);
}

fn read_tensor<const K: usize>(flat: &[f64], kin: usize) -> DualTensor<f64, K> {
    let mut t = DualTensor::zero();
    for (e, x) in t.0.iter_mut().flatten().enumerate() {
        *x = read_hmd::<K>(&flat[e * 2 * kin..], kin);
    }
    t
}

/// How `ik_many` decides the status, and whether it writes the error estimates.
#[derive(Clone, Copy)]
struct IkMode {
    /// The running error bound (`Chain3C::inverse_tracked_raw`) instead of the
    /// conditioning estimate (`inverse_raw`).
    tracked: bool,
}

/// Raw IK over a flat batch: targets with `kin >= K` coefficients per entry in, joints and
/// status out, and the error estimates when `error` is not empty (2 per target). With
/// `check`, each finite target must be a valid hyper-state (orthogonal, proper); a target
/// with a non-finite coefficient goes to the kernel, whose FINITE bit reports it.
#[allow(clippy::too_many_arguments)]
fn ik_many<const K: usize>(
    chain: &Chain3C<f64>,
    targets: &[f64],
    kin: usize,
    check: bool,
    mode: IkMode,
    joints: &mut [f64],
    status: &mut [u32],
    error: &mut [f64],
) -> Result<(), (usize, TargetError)> {
    let tin = 18 * kin;
    let jout = 12 * K;
    for (i, (j, s)) in joints
        .chunks_exact_mut(jout)
        .zip(status.chunks_exact_mut(2))
        .enumerate()
    {
        let t = &targets[i * tin..(i + 1) * tin];
        let tensor = read_tensor::<K>(t, kin);
        if check && t.iter().all(|x| x.is_finite()) {
            HyperState::from_tensor(tensor).map_err(|e| (i, e))?;
        }
        let raw = if mode.tracked {
            chain.inverse_tracked_raw::<K>(&tensor)
        } else {
            chain.inverse_raw::<K>(&tensor)
        };
        for (b, branch) in raw.joints.iter().enumerate() {
            for (q, joint) in branch.iter().enumerate() {
                write_hmd(joint, &mut j[(b * 3 + q) * 2 * K..]);
            }
        }
        s.copy_from_slice(&raw.status_bits());
        if !error.is_empty() {
            error[2 * i..2 * i + 2].copy_from_slice(&raw.error);
        }
    }
    Ok(())
}

fn fk_many<const K: usize>(chain: &Chain3C<f64>, joints: &[f64], targets: &mut [f64]) {
    for (j, t) in joints
        .chunks_exact(6 * K)
        .zip(targets.chunks_exact_mut(18 * K))
    {
        let q = [0, 1, 2].map(|i| read_hmd::<K>(&j[i * 2 * K..], K));
        chain
            .forward_tensor(&q)
            .to_flat(t)
            .expect("the chunk has 18 K values");
    }
}

fn hyper_from_poses_many<const K: usize>(
    poses: &[f64],
    targets: &mut [f64],
) -> Result<(), (usize, TargetError)> {
    for (i, (p, t)) in poses
        .chunks_exact(16 * K)
        .zip(targets.chunks_exact_mut(18 * K))
        .enumerate()
    {
        let g: [Matrix4<f64>; K] =
            core::array::from_fn(|k| Matrix4::from_fn(|r, c| p[k * 16 + r * 4 + c]));
        let h = HyperState::<K>::from_pose_derivatives(&g).map_err(|e| (i, e))?;
        h.tensor().to_flat(t).expect("the chunk has 18 K values");
    }
    Ok(())
}

fn poses_from_hyper_many<const K: usize>(
    targets: &[f64],
    poses: &mut [f64],
) -> Result<(), (usize, TargetError)> {
    for (i, (t, p)) in targets
        .chunks_exact(18 * K)
        .zip(poses.chunks_exact_mut(16 * K))
        .enumerate()
    {
        let h = HyperState::<K>::from_tensor(read_tensor::<K>(t, K)).map_err(|e| (i, e))?;
        for (k, g) in h.pose_derivatives().iter().enumerate() {
            for r in 0..4 {
                for c in 0..4 {
                    p[k * 16 + r * 4 + c] = g[(r, c)];
                }
            }
        }
    }
    Ok(())
}

/// Targets per stretch without the GIL: between stretches the GIL is taken back to check
/// for signals, so that Ctrl-C interrupts a long batch with KeyboardInterrupt.
const CHUNK: usize = 1 << 14;

/// Runs `f` over `0..n` in stretches of [`CHUNK`] with the GIL released; stops at the
/// first error of `f` (returned inside `Ok`) or at a pending signal (`Err`).
fn chunked<E: Send>(
    py: Python<'_>,
    n: usize,
    mut f: impl FnMut(std::ops::Range<usize>) -> Result<(), E> + Send,
) -> PyResult<Result<(), E>> {
    let mut start = 0;
    while start < n {
        let end = (start + CHUNK).min(n);
        let r = py.detach(|| f(start..end));
        if r.is_err() {
            return Ok(r);
        }
        py.check_signals()?;
        start = end;
    }
    Ok(Ok(()))
}

/// A `[f64; 3]` from a sequence of three real numbers.
fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let arr = f64_array(obj, name)?;
    let ro = readonly(&arr)?;
    let data = c_order_data(&ro);
    if arr.shape() != [3] {
        return Err(value_error(format!(
            "{name} must have 3 components (shape (3,)), got shape {}",
            shape_str(arr.shape())
        )));
    }
    Ok([data[0], data[1], data[2]])
}

/// A line of space (a unit dual vector `direction + eps0 moment`), the axis of a
/// cylindrical joint.
///
/// Give the direction and either the moment about the origin (`moment = p x direction`
/// for a point p on the line) or a point on the line; with neither, the line passes
/// through the origin. A direction that is not unit is normalized (and the moment
/// divided by the same length). Raises ValueError for a zero or non-finite direction, a
/// non-finite moment or point, or a moment not orthogonal to the direction.
#[pyclass(name = "Line", module = "hmd", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
struct PyLine {
    inner: Line<f64>,
}

#[pymethods]
impl PyLine {
    #[new]
    #[pyo3(signature = (direction, moment = None, point = None))]
    fn new(
        direction: &Bound<'_, PyAny>,
        moment: Option<&Bound<'_, PyAny>>,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let d = vec3(direction, "direction")?;
        let line = match (moment, point) {
            (Some(_), Some(_)) => {
                return Err(value_error(
                    "give either moment or point for a Line, not both",
                ))
            }
            (Some(m), None) => Line::new(d, vec3(m, "moment")?),
            (None, Some(p)) => Line::through_point(d, vec3(p, "point")?),
            (None, None) => Line::new(d, [0.0; 3]),
        };
        line.map(|inner| PyLine { inner })
            .map_err(|e| value_error(e.to_string()))
    }

    /// The unit direction.
    #[getter]
    fn direction(&self) -> (f64, f64, f64) {
        let d = self.inner.direction();
        (d[0], d[1], d[2])
    }

    /// The moment about the origin, `p x direction` for a point p on the line.
    #[getter]
    fn moment(&self) -> (f64, f64, f64) {
        let m = self.inner.moment();
        (m[0], m[1], m[2])
    }

    /// The point of the line closest to the origin.
    fn closest_point(&self) -> (f64, f64, f64) {
        let p = self.inner.closest_point();
        (p[0], p[1], p[2])
    }

    /// Pickling: the stored direction and moment, restored exactly.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (Vec3, Vec3))> {
        let f = py.import("hmd._hmd")?.getattr("_line_from_state")?;
        Ok((f, (self.direction(), self.moment())))
    }

    fn __repr__(&self) -> String {
        let (d, m) = (self.inner.direction(), self.inner.moment());
        let f = |v: [f64; 3]| format!("({:?}, {:?}, {:?})", v[0], v[1], v[2]);
        format!("Line(direction={}, moment={})", f(d), f(m))
    }
}

/// A spatial chain of three cylindrical (screw) joints, given by their lines in the base
/// frame at the zero configuration, base to tip (the paper's kinematic map, Eq. 17).
///
/// Raises ValueError when consecutive axes are parallel (the Main Theorem needs
/// Re(u2 x u1) != 0 and Re(u2 x u3) != 0).
#[pyclass(name = "Chain3C", module = "hmd", frozen, eq)]
#[derive(PartialEq)]
struct PyChain {
    inner: Chain3C<f64>,
}

#[pymethods]
impl PyChain {
    #[new]
    fn new(lines: &Bound<'_, PyAny>) -> PyResult<Self> {
        let lines: Vec<PyLine> = lines.extract().map_err(|_| {
            value_error("lines must be a sequence of 3 hmd.Line objects, base to tip")
        })?;
        let lines: [PyLine; 3] = lines.try_into().map_err(|l: Vec<PyLine>| {
            value_error(format!(
                "a Chain3C needs exactly 3 lines (base to tip), got {}",
                l.len()
            ))
        })?;
        Chain3C::new(lines.map(|l| l.inner))
            .map(|inner| PyChain { inner })
            .map_err(|e| value_error(e.to_string()))
    }

    /// The joint lines, base to tip.
    #[getter]
    fn lines(&self) -> Vec<PyLine> {
        self.inner
            .lines()
            .iter()
            .map(|&inner| PyLine { inner })
            .collect()
    }

    /// Pickling: `Chain3C(lines)`, the lines restored exactly.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyType>, (Vec<PyLine>,))> {
        Ok((slf.get_type(), (slf.get().lines(),)))
    }

    fn __repr__(&self) -> String {
        let l = self.lines();
        format!(
            "Chain3C([{}, {}, {}])",
            l[0].__repr__(),
            l[1].__repr__(),
            l[2].__repr__()
        )
    }

    /// Closed-form inverse kinematics on the hyper-state (Algorithm 1), both branches.
    ///
    /// targets: float64 array [..., 3, 3, 2, K] (row, column, re/du, Taylor coefficient),
    ///     one target or any batch shape; other real dtypes are converted to float64 (a
    ///     copy), non-contiguous arrays are copied once.
    /// order: solve up to this order (0 to 10) using the first order + 1 coefficients;
    ///     default K - 1.
    /// check: validate each finite target as a hyper-state (orthogonal, proper) and raise
    ///     ValueError naming the first bad one; check=False solves whatever is given.
    ///     Targets with NaN or infinite coefficients are never an error: their branches
    ///     come back without the FINITE bit.
    ///
    /// Returns (joints, status): joints float64 [..., 2, 3, 2, K] (branch, joint,
    /// re = angle / du = translation, coefficient), branch 0 the paper's primary solution;
    /// status uint32 [..., 2], the bits REACHABLE | REGULAR | NONDEGENERATE | FINITE per
    /// branch (hmd.valid(status) masks the valid ones). Only valid branches are solutions.
    #[pyo3(signature = (targets, order = None, check = true))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        order: Option<i64>,
        check: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        self.ik_impl(py, targets, order, check, IkMode { tracked: false }, false)
    }

    /// Inverse kinematics with each branch's error estimate.
    ///
    /// targets, order, check: as for ik.
    /// tracked: decide the status and the estimate by the running error bound (a
    ///     first-order bound on every coefficient's rounding error, carried through the
    ///     whole computation: far fewer accurate branches rejected than by the default
    ///     conditioning rule, at about 4.5 times the work); False (the default) gives
    ///     ik's status.
    ///
    /// Returns (joints, status, error): joints and status as for ik; error float64
    /// [..., 2], per branch the estimated relative error of its least accurate
    /// coefficient, |x - x_exact| / max(1, |x|) (at most 1e-9 on a valid branch; inf or
    /// NaN where the branch is singular).
    #[pyo3(signature = (targets, order = None, check = true, tracked = false))]
    fn ik_with_error<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        order: Option<i64>,
        check: bool,
        tracked: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        self.ik_impl(py, targets, order, check, IkMode { tracked }, true)
    }

    /// How well conditioned the inverse is at each target, from its pose (real parts).
    ///
    /// targets: [..., 3, 3, 2, K] as for ik; the pose (eps^0 coefficients) must be
    ///     orthogonal and proper (else ValueError); a target with a non-finite
    ///     coefficient gets NaN.
    ///
    /// Returns float64 [..., 2]: [..., 0] = d / sqrt(a^2 + b^2) (Eq. 25-29), 0 at a singular
    /// target where the branches coincide; [..., 1] = |u1 x R u3| (22), 0 at a degenerate
    /// target. Both in [0, 1]; near 0 the higher-order coefficients lose accuracy roughly
    /// by a factor 1 / value per order.
    fn conditioning<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let arr = f64_array(targets, "targets")?;
        let (batch, kin) = split_shape(
            "targets",
            arr.shape(),
            &[Some(3), Some(3), Some(2), None],
            "(..., 3, 3, 2, K) (row, column, re/du, coefficient)",
        )?;
        check_k("targets", kin)?;
        let n: usize = batch.iter().product();
        let ro = readonly(&arr)?;
        let data = c_order_data(&ro);
        let chain = self.inner;
        let mut out = vec![0.0; n * 2];
        let res = chunked(py, n, |r| {
            conditioning_many(
                &chain,
                &data[r.start * 18 * kin..r.end * 18 * kin],
                kin,
                &mut out[r.start * 2..r.end * 2],
            )
            .map_err(|(i, e)| (r.start + i, e))
        })?;
        if let Err((i, e)) = res {
            return Err(value_error(format!(
                "{}: {e}",
                batch_index("targets", &batch, i)
            )));
        }
        let mut shape = batch;
        shape.push(2);
        PyArray1::from_vec(py, out).reshape(shape)
    }

    /// Forward kinematics on the hyper-state (Eq. 17).
    ///
    /// joints: float64 array [..., 3, 2, K] (joint, re = angle / du = translation,
    ///     Taylor coefficient), base to tip; a branch of ik's output, joints[..., b, :, :, :].
    ///
    /// Returns the tip's hyper-state (dual tensor) as float64 [..., 3, 3, 2, K].
    fn fk<'py>(
        &self,
        py: Python<'py>,
        joints: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let arr = f64_array(joints, "joints")?;
        let (batch, k) = split_shape(
            "joints",
            arr.shape(),
            &[Some(3), Some(2), None],
            "(..., 3, 2, K) (joint, re = angle / du = translation, coefficient)",
        )?;
        check_k("joints", k)?;
        let n: usize = batch.iter().product();
        let ro = readonly(&arr)?;
        let data = c_order_data(&ro);
        let chain = self.inner;
        let mut out = vec![0.0; n * 18 * k];
        let done: Result<(), ()> = chunked(py, n, |r| {
            with_k!(
                k,
                fk_many(
                    &chain,
                    &data[r.start * 6 * k..r.end * 6 * k],
                    &mut out[r.start * 18 * k..r.end * 18 * k],
                )
            );
            Ok(())
        })?;
        debug_assert!(done.is_ok());
        let mut shape = batch;
        shape.extend_from_slice(&[3, 3, 2, k]);
        PyArray1::from_vec(py, out).reshape(shape)
    }
}

/// Conditioning of each target (the pose, eps^0 coefficients): `[regular, nondegenerate]`,
/// NaN for a target with a non-finite coefficient.
fn conditioning_many(
    chain: &Chain3C<f64>,
    targets: &[f64],
    kin: usize,
    out: &mut [f64],
) -> Result<(), (usize, TargetError)> {
    for (i, o) in out.chunks_exact_mut(2).enumerate() {
        let t = &targets[i * 18 * kin..(i + 1) * 18 * kin];
        if !t.iter().all(|x| x.is_finite()) {
            o.fill(f64::NAN);
            continue;
        }
        let pose = HyperState::<1>::from_tensor(read_tensor::<1>(t, kin)).map_err(|e| (i, e))?;
        let c = chain.conditioning(&pose);
        o.copy_from_slice(&[c.regular, c.nondegenerate]);
    }
    Ok(())
}

/// Hyper-states from pose derivatives (Eq. 3-6).
///
/// poses: float64 array [..., K, 4, 4]: the pose g and its time derivatives g', g'', ...
///     (homogeneous matrices, last rows [0 0 0 1] for g and [0 0 0 0] for the derivatives).
///
/// Returns the targets [..., 3, 3, 2, K] (Taylor coefficients). Raises ValueError when a
/// pose is not homogeneous, not finite, not orthogonal or not proper.
#[pyfunction]
fn hyper_state_from_pose_derivatives<'py>(
    py: Python<'py>,
    poses: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let arr = f64_array(poses, "poses")?;
    let (batch, k) = match arr.shape() {
        s if s.len() >= 3 && s[s.len() - 2..] == [4, 4] => {
            (s[..s.len() - 3].to_vec(), s[s.len() - 3])
        }
        s => {
            return Err(value_error(format!(
                "poses must have shape (..., K, 4, 4) (g, g', g'', ... as homogeneous matrices), got {}",
                shape_str(s)
            )))
        }
    };
    check_k("poses", k)?;
    let n: usize = batch.iter().product();
    let ro = readonly(&arr)?;
    let data = c_order_data(&ro);
    let mut out = vec![0.0; n * 18 * k];
    let res = chunked(py, n, |r| {
        with_k!(
            k,
            hyper_from_poses_many(
                &data[r.start * 16 * k..r.end * 16 * k],
                &mut out[r.start * 18 * k..r.end * 18 * k],
            )
        )
        .map_err(|(i, e)| (r.start + i, e))
    })?;
    if let Err((i, e)) = res {
        return Err(value_error(format!(
            "{}: {e}",
            batch_index("poses", &batch, i)
        )));
    }
    let mut shape = batch;
    shape.extend_from_slice(&[3, 3, 2, k]);
    PyArray1::from_vec(py, out).reshape(shape)
}

/// Pose derivatives from hyper-states, the inverse of hyper_state_from_pose_derivatives.
///
/// target: float64 array [..., 3, 3, 2, K]; each must be a valid hyper-state (finite,
///     orthogonal, proper), else ValueError.
///
/// Returns g, g', g'', ... as float64 [..., K, 4, 4].
#[pyfunction]
fn pose_derivatives_from_hyper_state<'py>(
    py: Python<'py>,
    target: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let arr = f64_array(target, "target")?;
    let (batch, k) = split_shape(
        "target",
        arr.shape(),
        &[Some(3), Some(3), Some(2), None],
        "(..., 3, 3, 2, K) (row, column, re/du, coefficient)",
    )?;
    check_k("target", k)?;
    let n: usize = batch.iter().product();
    let ro = readonly(&arr)?;
    let data = c_order_data(&ro);
    let mut out = vec![0.0; n * 16 * k];
    let res = chunked(py, n, |r| {
        with_k!(
            k,
            poses_from_hyper_many(
                &data[r.start * 18 * k..r.end * 18 * k],
                &mut out[r.start * 16 * k..r.end * 16 * k],
            )
        )
        .map_err(|(i, e)| (r.start + i, e))
    })?;
    if let Err((i, e)) = res {
        return Err(value_error(format!(
            "{}: {e}",
            batch_index("target", &batch, i)
        )));
    }
    let mut shape = batch;
    shape.extend_from_slice(&[k, 4, 4]);
    PyArray1::from_vec(py, out).reshape(shape)
}

/// The paper's example (Fig. 1, with the corrected moment of u2 of its errata).
///
/// Returns (lines, target): the three joint lines (a list of Line, base to tip) and the
/// order-3 target, float64 [3, 3, 2, 4]. Chain3C(lines).ik(target) reproduces Fig. 2.
#[pyfunction]
fn paper_example<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
    let s = core::f64::consts::FRAC_1_SQRT_2;
    let lines = [
        ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([s, 0.0, s], [0.5 * s, 0.0, -0.5 * s]),
        ([-s, -s, 0.0], [1.0, -1.0, 0.0]),
    ]
    .map(|(d, m)| Line::new(d, m).map(|inner| PyLine { inner }));
    let mut list = Vec::new();
    for l in lines {
        list.push(l.map_err(|e| value_error(e.to_string()))?);
    }
    // Fig. 1: entry (row, column) as (re: eps^0..eps^3, du: eps0 eps^0..eps^3).
    #[rustfmt::skip]
    let target: [[([f64; 4], [f64; 4]); 3]; 3] = [
        [([1., 0., 0., 0.], [0., 0., 0., -6.]), ([0., 0., 0., 3.], [0., 0., 18., 0.]), ([0., 0., 1., 0.], [0., 6., 0., -35.])],
        [([0., 0., 0., 3.], [0., 0., 19., 0.]), ([1., 0., -18., 0.], [0., -6., 0., 30.]), ([0., -6., 0., 36.], [-1., 0., 17., -1.])],
        [([0., 0., -1., 0.], [0., -6., 0., 38.]), ([0., 6., 0., -36.], [1., 0., -17., 1.]), ([1., 0., -18., 0.], [0., -6., 0., 24.])],
    ];
    let flat: Vec<f64> = target
        .iter()
        .flatten()
        .flat_map(|(re, du)| re.iter().chain(du).copied())
        .collect();
    let target = PyArray1::from_vec(py, flat).reshape([3, 3, 2, 4])?;
    PyTuple::new(
        py,
        [
            pyo3::types::PyList::new(py, list)?.into_any(),
            target.into_any(),
        ],
    )
}

/// Unpickles a Line: the direction and moment as stored (validated as by `Line`, kept bit
/// for bit when they already are a unit line, which re-normalizing could move by an ulp).
#[pyfunction]
fn _line_from_state(direction: [f64; 3], moment: [f64; 3]) -> PyResult<PyLine> {
    let checked = Line::new(direction, moment).map_err(|e| value_error(e.to_string()))?;
    let close = |a: [f64; 3], b: [f64; 3]| {
        (0..3).all(|i| (a[i] - b[i]).abs() <= 1e-15 * b[i].abs().max(1.0))
    };
    let inner = if close(checked.direction(), direction) && close(checked.moment(), moment) {
        Line::new_unchecked(direction, moment)
    } else {
        checked
    };
    Ok(PyLine { inner })
}

/// Reads a robot TOML file (DESIGN.md's format, the one the `hmd` command reads): a 3C
/// chain (three `[[joint]]` tables) or an OPW arm (an `[opw]` table).
///
/// path: str or os.PathLike.
///
/// Returns a Chain3C or an OpwArm (lengths in metres). Raises FileNotFoundError (an
/// OSError) for a missing file, OSError when it cannot be read, and ValueError for
/// anything wrong inside it, with the message of the `hmd` command naming the file,
/// line and column (`robot.toml:7:6: opw.c2: ...`).
#[pyfunction]
fn load_robot<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyAny>> {
    use hmd::files::{FileErrorKind, RobotFile};
    let file = py.detach(|| RobotFile::from_file(&path));
    let robot = file.map_err(|e| match e.kind {
        FileErrorKind::Io(_) => {
            let missing =
                std::fs::metadata(&path).is_err_and(|m| m.kind() == std::io::ErrorKind::NotFound);
            if missing {
                PyFileNotFoundError::new_err(e.to_string())
            } else {
                PyOSError::new_err(e.to_string())
            }
        }
        _ => value_error(e.to_string()),
    })?;
    match robot {
        RobotFile::Chain3C(r) => {
            let inner = r
                .chain()
                .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
            Ok(Bound::new(py, PyChain { inner })?.into_any())
        }
        RobotFile::Opw(r) => {
            let inner = opw::checked_arm(r.parameters, r.offsets, r.sign_corrections)
                .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
            Ok(Bound::new(py, opw::PyOpwArm { inner })?.into_any())
        }
    }
}

/// The output layout of one robot kind's IK: `branches` slots of `joints` joints each.
#[derive(Clone, Copy)]
pub(crate) struct IkLayout {
    pub(crate) branches: usize,
    pub(crate) joints: usize,
}

/// One IK batch kernel: (targets, K of the input, K solved, check, joints, status,
/// error) over a range of targets; `error` is empty when no estimate is wanted.
pub(crate) type IkBatch<'a> = dyn Fn(
        &[f64],
        usize,
        usize,
        bool,
        &mut [f64],
        &mut [u32],
        &mut [f64],
    ) -> Result<(), (usize, TargetError)>
    + Sync
    + 'a;

/// `ik` and `ik_with_error` of every robot kind: reads and checks the targets, runs
/// `solve` in chunks without the GIL and returns (joints, status) or, `with_error`,
/// (joints, status, error).
#[allow(clippy::too_many_arguments)]
pub(crate) fn ik_arrays<'py>(
    py: Python<'py>,
    targets: &Bound<'py, PyAny>,
    order: Option<i64>,
    check: bool,
    layout: IkLayout,
    with_error: bool,
    solve: &IkBatch<'_>,
) -> PyResult<Bound<'py, PyTuple>> {
    let arr = f64_array(targets, "targets")?;
    let (batch, kin, k) = target_order(&arr, order)?;
    let n: usize = batch.iter().product();
    let ro = readonly(&arr)?;
    let data = c_order_data(&ro);
    let (b, jo) = (layout.branches, layout.branches * layout.joints * 2 * k);
    let mut joints = vec![0.0; n * jo];
    let mut status = vec![0u32; n * b];
    let mut error = vec![0.0; if with_error { n * b } else { 0 }];
    let res = chunked(py, n, |r| {
        let e: &mut [f64] = if with_error {
            &mut error[r.start * b..r.end * b]
        } else {
            &mut []
        };
        solve(
            &data[r.start * 18 * kin..r.end * 18 * kin],
            kin,
            k,
            check,
            &mut joints[r.start * jo..r.end * jo],
            &mut status[r.start * b..r.end * b],
            e,
        )
        .map_err(|(i, e)| (r.start + i, e))
    })?;
    if let Err((i, e)) = res {
        return Err(value_error(format!(
            "{}: {e} (pass check=False to solve unvalidated targets)",
            batch_index("targets", &batch, i)
        )));
    }
    let mut jshape = batch.clone();
    jshape.extend_from_slice(&[b, layout.joints, 2, k]);
    let mut sshape = batch;
    sshape.push(b);
    let joints = PyArray1::from_vec(py, joints).reshape(jshape)?;
    let status = PyArray1::from_vec(py, status).reshape(sshape.clone())?;
    if with_error {
        let error = PyArray1::from_vec(py, error).reshape(sshape)?;
        PyTuple::new(py, [joints.into_any(), status.into_any(), error.into_any()])
    } else {
        PyTuple::new(py, [joints.into_any(), status.into_any()])
    }
}

impl PyChain {
    /// `ik` and `ik_with_error`: (joints, status) or, `with_error`, (joints, status, error).
    fn ik_impl<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        order: Option<i64>,
        check: bool,
        mode: IkMode,
        with_error: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let chain = self.inner;
        let layout = IkLayout {
            branches: 2,
            joints: 3,
        };
        ik_arrays(
            py,
            targets,
            order,
            check,
            layout,
            with_error,
            &|t, kin, k, check, j, s, e| with_k!(k, ik_many(&chain, t, kin, check, mode, j, s, e)),
        )
    }
}

/// Benchmark helper: seconds per target of the IK loop inside Rust (the loop `ik` runs,
/// without the binding's conversions), best of `repeats` runs over `targets`.
#[pyfunction]
#[pyo3(signature = (chain, targets, repeats = 5, check = true))]
fn _ik_loop_seconds(
    py: Python<'_>,
    chain: &PyChain,
    targets: &Bound<'_, PyArrayDyn<f64>>,
    repeats: usize,
    check: bool,
) -> PyResult<f64> {
    let (batch, k) = split_shape(
        "targets",
        targets.shape(),
        &[Some(3), Some(3), Some(2), None],
        "(..., 3, 3, 2, K)",
    )?;
    check_k("targets", k)?;
    let n: usize = batch.iter().product();
    let ro = readonly(targets)?;
    let data = c_order_data(&ro);
    let chain = chain.inner;
    let best = py.detach(|| {
        let mut joints = vec![0.0; n * 12 * k];
        let mut status = vec![0u32; n * 2];
        let mut best = f64::INFINITY;
        for _ in 0..repeats.max(1) {
            let t0 = Instant::now();
            let _ = with_k!(
                k,
                ik_many(
                    &chain,
                    &data,
                    k,
                    check,
                    IkMode { tracked: false },
                    &mut joints,
                    &mut status,
                    &mut []
                )
            );
            best = best.min(t0.elapsed().as_secs_f64());
        }
        best
    });
    Ok(best / n.max(1) as f64)
}

/// The compiled part of the `hmd` package.
#[pymodule]
fn _hmd(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLine>()?;
    m.add_class::<PyChain>()?;
    m.add_class::<opw::PyOpwArm>()?;
    m.add_function(wrap_pyfunction!(load_robot, m)?)?;
    m.add_function(wrap_pyfunction!(_line_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(opw::_opw_arm_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(hyper_state_from_pose_derivatives, m)?)?;
    m.add_function(wrap_pyfunction!(pose_derivatives_from_hyper_state, m)?)?;
    m.add_function(wrap_pyfunction!(paper_example, m)?)?;
    m.add_function(wrap_pyfunction!(_ik_loop_seconds, m)?)?;
    m.add("REACHABLE", Status::REACHABLE.0)?;
    m.add("REGULAR", Status::REGULAR.0)?;
    m.add("NONDEGENERATE", Status::NONDEGENERATE.0)?;
    m.add("FINITE", Status::FINITE.0)?;
    m.add("VALID", Status::VALID.0)?;
    m.add("MAX_ORDER", MAX_ORDER)?;
    Ok(())
}
