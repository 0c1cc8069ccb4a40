//! Tracing the runtime's generic `Chain3C` and `OpwArm` inverse and forward kinematics.

use crate::abi::{AbiParam, KernelKind, Role, Signature};
use crate::sym::{Kernel, ScalarType, Sym, Tracer};
use crate::{checked_opw, with_order, Axes, CodegenError, KernelSpec, RobotKind, WithOrder};
use hmd_runtime::{Chain3C, DualTensor, Hmd, Line, Multidual, OpwArm, RawOpwSolution, Real};

/// The input parameters of a signature, declared on the tracer one at a time (in
/// signature order) when the traced code asks for them, so that constants made before
/// keep the smaller ids (the canonical operand order of commutative nodes).
pub(crate) struct Inputs<'a> {
    tracer: &'a mut Tracer,
    params: std::vec::IntoIter<&'a AbiParam>,
}

impl Inputs<'_> {
    /// Declares the next input parameter and returns its scalars.
    fn next(&mut self) -> Vec<Sym> {
        let p = self
            .params
            .next()
            .expect("the traced code reads only the ABI's inputs");
        self.tracer.input_array(p.name(), p.len())
    }
}

/// Traces `f` on the inputs of `sig`: `f` declares each input parameter (name and length
/// from the ABI) as it reads it and returns the values of each output parameter, which
/// are declared with their number checked against the ABI.
pub(crate) fn trace(
    sig: &Signature,
    f: impl FnOnce(&mut Inputs) -> Vec<Vec<Sym>>,
) -> Result<Kernel, CodegenError> {
    let real = sig
        .params()
        .iter()
        .map(|p| p.scalar())
        .find(|s| s.is_float())
        .unwrap_or(ScalarType::F64);
    let mut t = Tracer::new_for(real)?;
    let (ins, outs): (Vec<&AbiParam>, Vec<&AbiParam>) =
        sig.params().iter().partition(|p| p.role() == Role::Input);
    debug_assert!(
        sig.params()[..ins.len()]
            .iter()
            .all(|p| p.role() == Role::Input),
        "inputs come first"
    );
    let mut inputs = Inputs {
        tracer: &mut t,
        params: ins.into_iter(),
    };
    let values = f(&mut inputs);
    assert!(
        inputs.params.next().is_none(),
        "every input of {:?} is read",
        sig.kind()
    );
    assert_eq!(
        values.len(),
        outs.len(),
        "one value list per output of {:?}",
        sig.kind()
    );
    for (p, v) in outs.iter().zip(values) {
        assert_eq!(
            v.len(),
            p.len(),
            "`{}` of {:?} holds {} scalars",
            p.name(),
            sig.kind(),
            p.len()
        );
        t.output(p.name(), p.scalar(), &v);
    }
    Ok(t.finish())
}

/// The chain over `Sym`: constants, or the coordinates of the next input (`axes`).
fn chain(axes: &Axes, inputs: &mut Inputs) -> Chain3C<Sym> {
    let lines = match axes {
        Axes::Constant(lines) => lines.map(|l| {
            Line::new_unchecked(
                l.direction().map(Sym::from_f64),
                l.moment().map(Sym::from_f64),
            )
        }),
        Axes::Opw(_) | Axes::OpwRuntime => unreachable!("an OPW arm is traced by opw_arm"),
        Axes::Runtime => {
            let a = inputs.next();
            [0, 1, 2].map(|i| {
                let v = &a[6 * i..6 * i + 6];
                Line::new_unchecked([v[0], v[1], v[2]], [v[3], v[4], v[5]])
            })
        }
    };
    Chain3C::new_unchecked(lines)
}

/// The HMD number at `flat[at..]` (part x coefficient).
fn hmd_from<const K: usize>(flat: &[Sym], at: usize) -> Hmd<Sym, K> {
    let mut re = [Sym::from_f64(0.0); K];
    let mut du = re;
    re.copy_from_slice(&flat[at..at + K]);
    du.copy_from_slice(&flat[at + K..at + 2 * K]);
    Hmd::from_coefficients(re, du)
}

fn push_hmd<const K: usize>(out: &mut Vec<Sym>, h: &Hmd<Sym, K>) {
    out.extend_from_slice(&h.re.c);
    out.extend_from_slice(&h.du.c);
}

fn offset(sig: &Signature, name: &str, index: &[usize]) -> usize {
    sig.param(name)
        .and_then(|p| p.offset(index))
        .unwrap_or_else(|| panic!("{name}{index:?} is in the ABI of {:?}", sig.kind()))
}

/// The `target` input of `sig` (9 x 2K, row major) as a dual tensor.
fn target_from<const K: usize>(sig: &Signature, flat: &[Sym]) -> DualTensor<Sym, K> {
    DualTensor(
        [0, 1, 2]
            .map(|i| [0, 1, 2].map(|j| hmd_from::<K>(flat, offset(sig, "target", &[i, j, 0, 0])))),
    )
}

struct Ik<'a>(&'a Axes, ScalarType);

impl WithOrder for Ik<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let sig = KernelKind::Ik.signature_for(K, self.0, self.1);
        trace(&sig, |inputs| {
            let chain = chain(self.0, inputs);
            let flat = &inputs.next();
            let target = target_from::<K>(&sig, flat);
            let raw = chain.inverse_raw::<K>(&target);
            let mut joints = Vec::with_capacity(12 * K);
            for branch in &raw.joints {
                for j in branch {
                    push_hmd(&mut joints, j);
                }
            }
            vec![joints, raw.status.to_vec()]
        })
    }
}

struct IkError<'a>(&'a Axes, ScalarType);

impl WithOrder for IkError<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let sig = KernelKind::IkError.signature_for(K, self.0, self.1);
        trace(&sig, |inputs| {
            let chain = chain(self.0, inputs);
            let flat = &inputs.next();
            let target = target_from::<K>(&sig, flat);
            vec![chain.inverse_raw::<K>(&target).error.to_vec()]
        })
    }
}

struct IkTracked<'a>(&'a Axes, ScalarType);

impl WithOrder for IkTracked<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let sig = KernelKind::IkTracked.signature_for(K, self.0, self.1);
        trace(&sig, |inputs| {
            let chain = chain(self.0, inputs);
            let flat = &inputs.next();
            let target = target_from::<K>(&sig, flat);
            let raw = chain.inverse_tracked_raw::<K>(&target);
            let mut joints = Vec::with_capacity(12 * K);
            for branch in &raw.joints {
                for j in branch {
                    push_hmd(&mut joints, j);
                }
            }
            vec![joints, raw.status.to_vec(), raw.error.to_vec()]
        })
    }
}

struct Fk<'a>(&'a Axes, ScalarType);

impl WithOrder for Fk<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let sig = KernelKind::Fk.signature_for(K, self.0, self.1);
        trace(&sig, |inputs| {
            let chain = chain(self.0, inputs);
            let flat = &inputs.next();
            let joints = [0, 1, 2].map(|j| hmd_from::<K>(flat, offset(&sig, "joints", &[j, 0, 0])));
            let tensor = chain.forward_tensor::<K>(&joints);
            let mut target = Vec::with_capacity(18 * K);
            for h in tensor.0.iter().flatten() {
                push_hmd(&mut target, h);
            }
            vec![target]
        })
    }
}

/// The OPW arm over `Sym`: constants (the checked arm), or the next input (`params`).
fn opw_arm(axes: &Axes, inputs: &mut Inputs) -> OpwArm<Sym> {
    let v: Vec<Sym> = match axes {
        Axes::Opw(arm) => {
            let arm = checked_opw(arm).expect("validated by KernelSpec::validate");
            crate::opw_params_flat(&arm)
                .iter()
                .map(|&x| Sym::from_f64(x))
                .collect()
        }
        _ => inputs.next(),
    };
    OpwArm::from_flat_unchecked(&core::array::from_fn(|i| v[i]))
}

struct OpwIk<'a>(&'a Axes);

impl WithOrder for OpwIk<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let sig = KernelKind::Ik.signature_for(K, self.0, ScalarType::F64);
        trace(&sig, |inputs| {
            let arm = opw_arm(self.0, inputs);
            let flat = &inputs.next();
            let target = target_from::<K>(&sig, flat);
            let raw = arm.inverse_raw::<K>(&target);
            vec![opw_joints(&sig, &raw), raw.status.to_vec()]
        })
    }
}

/// The `joints` output of an OPW inverse: the angles only (the dual parts are zero,
/// revolute joints).
fn opw_joints<const K: usize>(sig: &Signature, raw: &RawOpwSolution<Sym, K>) -> Vec<Sym> {
    let mut joints = vec![Sym::from_f64(0.0); 48 * K];
    for (b, branch) in raw.joints.iter().enumerate() {
        for (j, h) in branch.iter().enumerate() {
            let at = offset(sig, "joints", &[b, j, 0]);
            joints[at..at + K].copy_from_slice(&h.re.c);
        }
    }
    joints
}

struct OpwIkError<'a>(&'a Axes);

impl WithOrder for OpwIkError<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let sig = KernelKind::IkError.signature_for(K, self.0, ScalarType::F64);
        trace(&sig, |inputs| {
            let arm = opw_arm(self.0, inputs);
            let flat = &inputs.next();
            let target = target_from::<K>(&sig, flat);
            vec![arm.error_estimates_raw::<K>(&target).to_vec()]
        })
    }
}

struct OpwIkTracked<'a>(&'a Axes);

impl WithOrder for OpwIkTracked<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let sig = KernelKind::IkTracked.signature_for(K, self.0, ScalarType::F64);
        trace(&sig, |inputs| {
            let arm = opw_arm(self.0, inputs);
            let flat = &inputs.next();
            let target = target_from::<K>(&sig, flat);
            let (raw, bounds) = arm.inverse_tracked_raw::<K>(&target);
            vec![opw_joints(&sig, &raw), raw.status.to_vec(), bounds.to_vec()]
        })
    }
}

struct OpwFk<'a>(&'a Axes);

impl WithOrder for OpwFk<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let sig = KernelKind::Fk.signature_for(K, self.0, ScalarType::F64);
        trace(&sig, |inputs| {
            let arm = opw_arm(self.0, inputs);
            let flat = &inputs.next();
            let joints: [Hmd<Sym, K>; 6] = core::array::from_fn(|j| {
                let at = offset(&sig, "joints", &[j, 0]);
                let mut re = [Sym::from_f64(0.0); K];
                re.copy_from_slice(&flat[at..at + K]);
                Hmd::new(Multidual { c: re }, Multidual::zero())
            });
            let tensor = arm.forward_tensor::<K>(&joints);
            let mut target = Vec::with_capacity(18 * K);
            for h in tensor.0.iter().flatten() {
                push_hmd(&mut target, h);
            }
            vec![target]
        })
    }
}

/// The error for a kernel kind an OPW arm does not have.
fn not_opw(kind: KernelKind, spec: &KernelSpec) -> CodegenError {
    CodegenError::Name {
        name: kind.c_suffix().into(),
        reason: format!(
            "robot `{}` is an OPW arm, which has the kernels {} only",
            spec.name,
            if spec.axes == Axes::OpwRuntime {
                "ik, fk, ik_error, ik_tracked and check_params (with runtime parameters)"
            } else {
                "ik, fk, ik_error and ik_tracked"
            }
        ),
    }
}

/// Traces `Chain3C::<Sym>::inverse_raw::<K>` for `spec`: the parameters of
/// [`Signature::ik`] (`[axes,] target, joints, status`).
/// For an OPW arm, `OpwArm::<Sym>::inverse_raw::<K>`: the parameters of
/// [`Signature::opw_ik`] (`[params,] target, joints, status`).
pub fn ik_kernel(spec: &KernelSpec) -> Result<Kernel, CodegenError> {
    spec.validate()?;
    if spec.axes.robot() == RobotKind::Opw {
        return with_order(spec.order, OpwIk(&spec.axes))?;
    }
    with_order(spec.order, Ik(&spec.axes, spec.scalar))?
}

/// Traces `Chain3C::<Sym>::forward_tensor::<K>` for `spec`: the parameters of
/// [`Signature::fk`] (`[axes,] joints, target`).
/// For an OPW arm, `OpwArm::<Sym>::forward_tensor::<K>`: the parameters of
/// [`Signature::opw_fk`] (`[params,] joints, target`).
pub fn fk_kernel(spec: &KernelSpec) -> Result<Kernel, CodegenError> {
    spec.validate()?;
    if spec.axes.robot() == RobotKind::Opw {
        return with_order(spec.order, OpwFk(&spec.axes))?;
    }
    with_order(spec.order, Fk(&spec.axes, spec.scalar))?
}

/// The kernel of `kind` for `spec`.
pub fn kernel(kind: KernelKind, spec: &KernelSpec) -> Result<Kernel, CodegenError> {
    match kind {
        KernelKind::Ik => ik_kernel(spec),
        KernelKind::Fk => fk_kernel(spec),
        KernelKind::IkError if spec.axes.robot() == RobotKind::Opw => {
            spec.validate()?;
            with_order(spec.order, OpwIkError(&spec.axes))?
        }
        KernelKind::IkTracked if spec.axes.robot() == RobotKind::Opw => {
            spec.validate()?;
            with_order(spec.order, OpwIkTracked(&spec.axes))?
        }
        KernelKind::CheckAxes if spec.axes.robot() == RobotKind::Opw => Err(not_opw(kind, spec)),
        KernelKind::CheckAxes => check_axes_kernel_for(spec.scalar),
        KernelKind::CheckParams if spec.axes != Axes::OpwRuntime => Err(CodegenError::Name {
            name: kind.c_suffix().into(),
            reason: format!(
                "robot `{}` has no runtime OPW parameters: check_params is a kernel of \
                     an OPW arm with runtime parameters only",
                spec.name
            ),
        }),
        KernelKind::CheckParams => check_params_kernel(),
        KernelKind::IkError => {
            spec.validate()?;
            with_order(spec.order, IkError(&spec.axes, spec.scalar))?
        }
        KernelKind::IkTracked => {
            spec.validate()?;
            with_order(spec.order, IkTracked(&spec.axes, spec.scalar))?
        }
    }
}

/// Traces the runtime's [`hmd_runtime::opw_params_flags`] (the conditions of
/// `OpwArm::new`, branch-free): parameters `params` (19 doubles) and `flags` (one `u32`
/// word).
pub fn check_params_kernel() -> Result<Kernel, CodegenError> {
    trace(&Signature::check_params(), |inputs| {
        let v = inputs.next();
        let mut flat = [Sym::from_f64(0.0); 19];
        flat.copy_from_slice(&v);
        vec![vec![hmd_runtime::opw_params_flags(&flat)]]
    })
}

/// Traces the runtime's [`hmd_runtime::axes_flags`] (the axis conditions of
/// `Chain3C::new`, branch-free): parameters `axes` (18 doubles) and `flags` (one `u32` word).
pub fn check_axes_kernel() -> Result<Kernel, CodegenError> {
    check_axes_kernel_for(ScalarType::F64)
}

/// [`check_axes_kernel`] reading `axes` in `real` (`F64` or `F32`).
pub fn check_axes_kernel_for(real: ScalarType) -> Result<Kernel, CodegenError> {
    trace(&Signature::check_axes().with_real(real), |inputs| {
        let a = inputs.next();
        let mut flat = [Sym::from_f64(0.0); 18];
        flat.copy_from_slice(&a);
        vec![vec![hmd_runtime::axes_flags(&flat)]]
    })
}
