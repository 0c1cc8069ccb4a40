//! Tracing the runtime's generic `Chain3C` inverse and forward kinematics.

use crate::sym::{Kernel, ScalarType, Sym, Tracer};
use crate::{with_order, Axes, CodegenError, KernelSpec, WithOrder};
use hmd_runtime::{Chain3C, DualTensor, Hmd, Line, Real};

/// The chain over `Sym`: constants, or the 18 coordinates of the input `axes`.
fn chain(tracer: &mut Tracer, axes: &Axes) -> Chain3C<Sym> {
    let lines = match axes {
        Axes::Constant(lines) => lines.map(|l| {
            Line::new_unchecked(
                l.direction().map(Sym::from_f64),
                l.moment().map(Sym::from_f64),
            )
        }),
        Axes::Runtime => {
            let a = tracer.input_array("axes", 18);
            [0, 1, 2].map(|i| {
                let v = &a[6 * i..6 * i + 6];
                Line::new_unchecked([v[0], v[1], v[2]], [v[3], v[4], v[5]])
            })
        }
    };
    Chain3C::new_unchecked(lines)
}

fn hmd_from<const K: usize>(flat: &[Sym]) -> Hmd<Sym, K> {
    let mut re = [Sym::from_f64(0.0); K];
    let mut du = re;
    re.copy_from_slice(&flat[..K]);
    du.copy_from_slice(&flat[K..2 * K]);
    Hmd::from_coefficients(re, du)
}

fn push_hmd<const K: usize>(out: &mut Vec<Sym>, h: &Hmd<Sym, K>) {
    out.extend_from_slice(&h.re.c);
    out.extend_from_slice(&h.du.c);
}

struct Ik<'a>(&'a Axes);

impl WithOrder for Ik<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let mut t = Tracer::new()?;
        let chain = chain(&mut t, self.0);
        let flat = t.input_array("target", 18 * K);
        let target = DualTensor::<Sym, K>(
            [0, 1, 2].map(|i| [0, 1, 2].map(|j| hmd_from::<K>(&flat[(3 * i + j) * 2 * K..]))),
        );
        let raw = chain.inverse_raw::<K>(&target);
        let mut joints = Vec::with_capacity(12 * K);
        for branch in &raw.joints {
            for j in branch {
                push_hmd(&mut joints, j);
            }
        }
        t.output("joints", ScalarType::F64, &joints);
        t.output("status", ScalarType::U32, &raw.status);
        Ok(t.finish())
    }
}

struct Fk<'a>(&'a Axes);

impl WithOrder for Fk<'_> {
    type Output = Result<Kernel, CodegenError>;
    fn call<const K: usize>(self) -> Self::Output {
        let mut t = Tracer::new()?;
        let chain = chain(&mut t, self.0);
        let flat = t.input_array("joints", 6 * K);
        let joints = [0, 1, 2].map(|j| hmd_from::<K>(&flat[j * 2 * K..]));
        let tensor = chain.forward_tensor::<K>(&joints);
        let mut target = Vec::with_capacity(18 * K);
        for h in tensor.0.iter().flatten() {
            push_hmd(&mut target, h);
        }
        t.output("target", ScalarType::F64, &target);
        Ok(t.finish())
    }
}

/// Traces `Chain3C::<Sym>::inverse_raw::<K>` for `spec`: parameters `[axes,] target,
/// joints, status` (flat layouts of the crate docs).
pub fn ik_kernel(spec: &KernelSpec) -> Result<Kernel, CodegenError> {
    spec.validate()?;
    with_order(spec.order, Ik(&spec.axes))?
}

/// Traces `Chain3C::<Sym>::forward_tensor::<K>` for `spec`: parameters `[axes,] joints,
/// target`.
pub fn fk_kernel(spec: &KernelSpec) -> Result<Kernel, CodegenError> {
    spec.validate()?;
    with_order(spec.order, Fk(&spec.axes))?
}

/// Traces the runtime's [`hmd_runtime::axes_flags`] (the axis conditions of
/// `Chain3C::new`, branch-free): parameters `axes` (18 doubles) and `flags` (one `u32` word).
pub fn check_axes_kernel() -> Result<Kernel, CodegenError> {
    let mut t = Tracer::new()?;
    let a = t.input_array("axes", 18);
    let mut flat = [Sym::from_f64(0.0); 18];
    flat.copy_from_slice(&a);
    let f = hmd_runtime::axes_flags(&flat);
    t.output("flags", ScalarType::U32, &[f]);
    Ok(t.finish())
}
