//! `hmd.OpwArm`: the 6R arms with an ortho-parallel basis and a spherical wrist of
//! `hmd_runtime::OpwArm`, all 8 branches over NumPy batches.
//!
//! Layouts: joints of one configuration `[..., 6, 2, K]` (joint, re = angle / du = 0,
//! coefficient); IK output joints `[..., 8, 6, 2, K]` (branch slot `4 shoulder + 2 elbow +
//! wrist`) and status `[..., 8]`.

use core::f64::consts::PI;

use hmd_runtime::{DualTensor, Hmd, HyperState, OpwArm, OpwParameters, Status, TargetError};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::{
    batch_index, c_order_data, check_k, chunked, f64_array, ik_arrays, read_hmd, read_tensor,
    readonly, shape_str, split_shape, target_order, value_error, write_hmd, IkLayout, PyLine,
};

/// Six real numbers from an array-like of shape (6,).
fn vec6(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 6]> {
    let arr = f64_array(obj, name)?;
    if arr.shape() != [6] {
        return Err(value_error(format!(
            "{name} must have 6 values, one per joint (shape (6,)), got shape {}",
            shape_str(arr.shape())
        )));
    }
    let ro = readonly(&arr)?;
    let d = c_order_data(&ro);
    Ok([d[0], d[1], d[2], d[3], d[4], d[5]])
}

/// Sign corrections as the runtime's `i8`: +1 and -1 pass, other whole numbers go to
/// `OpwArm::new` for its message, anything else gets the same message here.
fn signs6(obj: &Bound<'_, PyAny>) -> PyResult<[i8; 6]> {
    let v = vec6(obj, "sign_corrections")?;
    let mut out = [1i8; 6];
    for (j, (&x, o)) in v.iter().zip(out.iter_mut()).enumerate() {
        if x.fract() == 0.0 && (-128.0..=127.0).contains(&x) {
            *o = x as i8;
        } else {
            return Err(value_error(format!(
                "OPW sign correction of joint {} is {x:?}, must be +1 or -1",
                j + 1
            )));
        }
    }
    Ok(out)
}

/// The pickled state of an OpwArm: lengths a1..c4, offsets, sign corrections.
type OpwState = ([f64; 7], [f64; 6], [i32; 6]);

/// `OpwArm::new` with its error as a ValueError.
pub(crate) fn checked_arm(
    params: OpwParameters<f64>,
    offsets: [f64; 6],
    signs: [i8; 6],
) -> PyResult<OpwArm<f64>> {
    OpwArm::new(params, offsets, signs).map_err(|e| value_error(e.to_string()))
}

/// An industrial 6R arm with an ortho-parallel basis and a spherical wrist (OPW class,
/// Brandstötter, Angerer and Hofbaur 2014): the closed-form inverse of all 8 branches on
/// the hyper-state (pose, velocity, acceleration, ... at once).
///
/// a1, a2, b, c1, c2, c3, c4: the seven lengths (Fig. 2 of the OPW paper; any length
///     unit, the targets' translations in the same unit; the robot files use metres).
/// offsets: 6 joint offsets in rad (default 0), wrapped into (-pi, pi].
/// sign_corrections: 6 values +1 or -1 (default +1).
///
/// Joint values relate to the model angles by q = sign * joint - offset. Raises
/// ValueError with hmd-runtime's message for a non-finite value, c2 <= 0, a zero forearm
/// sqrt(a2^2 + c3^2), or a sign correction other than +1 or -1.
#[pyclass(name = "OpwArm", module = "hmd", frozen, eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PyOpwArm {
    pub(crate) inner: OpwArm<f64>,
}

/// Targets with at least `kin >= K` coefficients in, all 8 branches out; with `check`,
/// each finite target must be a valid hyper-state.
#[allow(clippy::too_many_arguments)]
fn ik_many<const K: usize>(
    arm: &OpwArm<f64>,
    tracked: bool,
    targets: &[f64],
    kin: usize,
    check: bool,
    joints: &mut [f64],
    status: &mut [u32],
    error: &mut [f64],
) -> Result<(), (usize, TargetError)> {
    let tin = 18 * kin;
    for (i, (j, s)) in joints
        .chunks_exact_mut(96 * K)
        .zip(status.chunks_exact_mut(8))
        .enumerate()
    {
        let t = &targets[i * tin..(i + 1) * tin];
        let tensor: DualTensor<f64, K> = read_tensor::<K>(t, kin);
        if check && t.iter().all(|x| x.is_finite()) {
            HyperState::from_tensor(tensor).map_err(|e| (i, e))?;
        }
        let (raw, bounds) = if tracked {
            let (raw, bounds) = arm.inverse_tracked_raw::<K>(&tensor);
            (raw, Some(bounds))
        } else {
            (arm.inverse_raw::<K>(&tensor), None)
        };
        for (b, branch) in raw.joints.iter().enumerate() {
            for (q, joint) in branch.iter().enumerate() {
                write_hmd(joint, &mut j[(b * 6 + q) * 2 * K..]);
            }
        }
        let bits = raw.status_bits();
        s.copy_from_slice(&bits);
        if !error.is_empty() {
            let e = bounds.unwrap_or_else(|| arm.error_estimates(&tensor, &bits.map(Status)));
            error[8 * i..8 * i + 8].copy_from_slice(&e);
        }
    }
    Ok(())
}

fn fk_many<const K: usize>(arm: &OpwArm<f64>, joints: &[f64], targets: &mut [f64]) {
    for (j, t) in joints
        .chunks_exact(12 * K)
        .zip(targets.chunks_exact_mut(18 * K))
    {
        let q: [Hmd<f64, K>; 6] = core::array::from_fn(|i| read_hmd::<K>(&j[i * 2 * K..], K));
        arm.forward_tensor(&q)
            .to_flat(t)
            .expect("the chunk has 18 K values");
    }
}

/// The conditioning measures of the 8 slots, `[arm, wrist]` each, from the pose.
fn conditioning_many(
    arm: &OpwArm<f64>,
    targets: &[f64],
    kin: usize,
    out: &mut [f64],
) -> Result<(), (usize, TargetError)> {
    for (i, o) in out.chunks_exact_mut(16).enumerate() {
        let t = &targets[i * 18 * kin..(i + 1) * 18 * kin];
        if !t.iter().all(|x| x.is_finite()) {
            o.fill(f64::NAN);
            continue;
        }
        let pose = HyperState::<1>::from_tensor(read_tensor::<1>(t, kin)).map_err(|e| (i, e))?;
        for (c, o) in arm.conditioning(&pose).iter().zip(o.chunks_exact_mut(2)) {
            o.copy_from_slice(&[c.arm, c.wrist]);
        }
    }
    Ok(())
}

#[pymethods]
impl PyOpwArm {
    #[new]
    #[pyo3(signature = (a1, a2, b, c1, c2, c3, c4, offsets = None, sign_corrections = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        a1: f64,
        a2: f64,
        b: f64,
        c1: f64,
        c2: f64,
        c3: f64,
        c4: f64,
        offsets: Option<&Bound<'_, PyAny>>,
        sign_corrections: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let params = OpwParameters {
            a1,
            a2,
            b,
            c1,
            c2,
            c3,
            c4,
        };
        let offsets = offsets.map(|o| vec6(o, "offsets")).transpose()?;
        let signs = sign_corrections.map(signs6).transpose()?;
        checked_arm(params, offsets.unwrap_or([0.0; 6]), signs.unwrap_or([1; 6]))
            .map(|inner| PyOpwArm { inner })
    }

    /// a1: offset of joint 2 from joint 1 along x.
    #[getter]
    fn a1(&self) -> f64 {
        self.inner.parameters().a1
    }
    /// a2: offset of the wrist centre from joint 3 along x (often negative).
    #[getter]
    fn a2(&self) -> f64 {
        self.inner.parameters().a2
    }
    /// b: lateral offset along y.
    #[getter]
    fn b(&self) -> f64 {
        self.inner.parameters().b
    }
    /// c1: height of joint 2 above the base.
    #[getter]
    fn c1(&self) -> f64 {
        self.inner.parameters().c1
    }
    /// c2: length from joint 2 to joint 3.
    #[getter]
    fn c2(&self) -> f64 {
        self.inner.parameters().c2
    }
    /// c3: length from joint 3 to the wrist centre along z.
    #[getter]
    fn c3(&self) -> f64 {
        self.inner.parameters().c3
    }
    /// c4: length from the wrist centre to the flange.
    #[getter]
    fn c4(&self) -> f64 {
        self.inner.parameters().c4
    }

    /// The joint offsets in rad, wrapped into (-pi, pi] (q = sign * joint - offset).
    #[getter]
    fn offsets(&self) -> [f64; 6] {
        *self.inner.offsets()
    }

    /// The sign corrections, +1 or -1 per joint.
    #[getter]
    fn sign_corrections(&self) -> [i32; 6] {
        self.inner.sign_corrections().map(|s| s as i32)
    }

    /// The six joint lines at the zero configuration (model angles 0), base to tip.
    fn joint_lines(&self) -> Vec<PyLine> {
        self.inner
            .joint_lines()
            .iter()
            .map(|&inner| PyLine { inner })
            .collect()
    }

    /// Pickling: the stored lengths, offsets and sign corrections, restored exactly.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, OpwState)> {
        let f = py.import("hmd._hmd")?.getattr("_opw_arm_from_state")?;
        let p = self.inner.parameters();
        Ok((
            f,
            (
                [p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4],
                self.offsets(),
                self.sign_corrections(),
            ),
        ))
    }

    fn __repr__(&self) -> String {
        let p = self.inner.parameters();
        let f = |v: &[f64]| {
            let s: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
            format!("({})", s.join(", "))
        };
        let s: Vec<String> = self
            .sign_corrections()
            .iter()
            .map(|x| x.to_string())
            .collect();
        format!(
            "OpwArm(a1={:?}, a2={:?}, b={:?}, c1={:?}, c2={:?}, c3={:?}, c4={:?}, offsets={}, sign_corrections=({}))",
            p.a1,
            p.a2,
            p.b,
            p.c1,
            p.c2,
            p.c3,
            p.c4,
            f(self.inner.offsets()),
            s.join(", ")
        )
    }

    /// Closed-form inverse kinematics on the hyper-state, all 8 branches.
    ///
    /// targets: float64 array [..., 3, 3, 2, K] (row, column, re/du, Taylor coefficient)
    ///     of the flange, one target or any batch shape; other real dtypes are converted
    ///     to float64 (a copy), non-contiguous arrays are copied once.
    /// order: solve up to this order (0 to 10) using the first order + 1 coefficients;
    ///     default K - 1.
    /// check: validate each finite target as a hyper-state (orthogonal, proper) and raise
    ///     ValueError naming the first bad one; check=False solves whatever is given.
    ///     Targets with NaN or infinite coefficients are never an error: their branches
    ///     come back without the FINITE bit.
    ///
    /// Returns (joints, status): joints float64 [..., 8, 6, 2, K] (branch slot, joint,
    /// re = angle / du = 0, coefficient), slot = 4 * shoulder + 2 * elbow + wrist
    /// (0 = front, elbow up, no flip; 1 = wrist flipped; 2 = elbow down; 4 = back);
    /// status uint32 [..., 8] (hmd.valid(status) masks the valid branches).
    #[pyo3(signature = (targets, order = None, check = true))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        order: Option<i64>,
        check: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        self.ik_impl(py, targets, order, check, false, false)
    }

    /// Inverse kinematics with each branch's error estimate.
    ///
    /// targets, order, check: as for ik.
    ///
    /// tracked: decide the status and the estimate by the running error bound (a
    ///     first-order bound on every coefficient's rounding error, carried through the
    ///     whole computation, OpwArm::inverse_tracked in Rust: many fewer accurate slots
    ///     rejected near singularities than by the default conditioning rule, at about 4
    ///     times the work); False (the default) gives ik's status.
    ///
    /// Returns (joints, status, error): joints and status as for ik (the same joints
    /// either way); error float64 [..., 8], per slot the estimated relative error of its
    /// least accurate coefficient (by default OPW_ERROR_GAIN eps / m^(n+1) from the
    /// conditioning m of the slot, with tracked=True the running bound; at most 1e-9 on a
    /// valid slot, inf where unreachable or not finite).
    #[pyo3(signature = (targets, order = None, check = true, tracked = false))]
    fn ik_with_error<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        order: Option<i64>,
        check: bool,
        tracked: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        self.ik_impl(py, targets, order, check, true, tracked)
    }

    /// Forward kinematics on the hyper-state: the flange's target for joint values.
    ///
    /// joints: float64 array [..., 6, 2, K] (joint, re = angle / du, Taylor coefficient),
    ///     base to tip; a branch of ik's output, joints[..., slot, :, :, :]. The du parts
    ///     (0 for these revolute joints) would be translations along the joint lines.
    ///
    /// Returns float64 [..., 3, 3, 2, K].
    fn fk<'py>(
        &self,
        py: Python<'py>,
        joints: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let arr = f64_array(joints, "joints")?;
        let (batch, k) = split_shape(
            "joints",
            arr.shape(),
            &[Some(6), Some(2), None],
            "(..., 6, 2, K) (joint, re = angle / du, coefficient)",
        )?;
        check_k("joints", k)?;
        let n: usize = batch.iter().product();
        let ro = readonly(&arr)?;
        let data = c_order_data(&ro);
        let arm = self.inner;
        let mut out = vec![0.0; n * 18 * k];
        let done: Result<(), ()> = chunked(py, n, |r| {
            with_k!(
                k,
                fk_many(
                    &arm,
                    &data[r.start * 12 * k..r.end * 12 * k],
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

    /// The conditioning measures of each branch slot, from each target's pose.
    ///
    /// targets: [..., 3, 3, 2, K] as for ik; the pose (eps^0 coefficients) must be
    ///     orthogonal and proper (else ValueError); a target with a non-finite
    ///     coefficient gets NaN.
    ///
    /// Returns float64 [..., 8, 2]: [..., slot, 0] the arm measure
    /// rho / (|a1| + c2 + kappa) sin(elbow) 4 c2 kappa / (c2 + kappa)^2 (0 at a
    /// shoulder or elbow singularity) and
    /// [..., slot, 1] = |sin q5| (0 at the wrist singularity). REGULAR needs the arm
    /// measure, NONDEGENERATE the product, above opw_min_conditioning(order).
    fn conditioning<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let arr = f64_array(targets, "targets")?;
        let (batch, kin, _) = target_order(&arr, None)?;
        let n: usize = batch.iter().product();
        let ro = readonly(&arr)?;
        let data = c_order_data(&ro);
        let arm = self.inner;
        let mut out = vec![0.0; n * 16];
        let res = chunked(py, n, |r| {
            conditioning_many(
                &arm,
                &data[r.start * 18 * kin..r.end * 18 * kin],
                kin,
                &mut out[r.start * 16..r.end * 16],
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
        shape.extend_from_slice(&[8, 2]);
        PyArray1::from_vec(py, out).reshape(shape)
    }
}

/// Unpickles an OpwArm: validated as by the constructor, the offsets kept bit for bit
/// where they already lie in (-pi, pi] (the constructor's wrapping may move an offset
/// by an ulp).
#[pyfunction]
pub(crate) fn _opw_arm_from_state(
    lengths: [f64; 7],
    offsets: [f64; 6],
    sign_corrections: &Bound<'_, PyAny>,
) -> PyResult<PyOpwArm> {
    let [a1, a2, b, c1, c2, c3, c4] = lengths;
    let params = OpwParameters {
        a1,
        a2,
        b,
        c1,
        c2,
        c3,
        c4,
    };
    let signs = signs6(sign_corrections)?;
    let checked = checked_arm(params, offsets, signs)?;
    let kept: [f64; 6] = core::array::from_fn(|i| {
        let o = offsets[i];
        if o > -PI && o <= PI {
            o
        } else {
            checked.offsets()[i]
        }
    });
    Ok(PyOpwArm {
        inner: OpwArm::new_unchecked(params, kept, *checked.sign_corrections()),
    })
}

impl PyOpwArm {
    /// `ik` and `ik_with_error`: (joints, status) or, `with_error`, (joints, status, error).
    fn ik_impl<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        order: Option<i64>,
        check: bool,
        with_error: bool,
        tracked: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let arm = self.inner;
        let layout = IkLayout {
            branches: 8,
            joints: 6,
        };
        ik_arrays(
            py,
            targets,
            order,
            check,
            layout,
            with_error,
            &|t, kin, k, check, j, s, e| with_k!(k, ik_many(&arm, tracked, t, kin, check, j, s, e)),
        )
    }
}
