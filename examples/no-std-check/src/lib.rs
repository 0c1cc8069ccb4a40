//! A `#![no_std]` library that calls the IK kernels of `hmd-runtime` built without its
//! `std` feature. It exists so that `cargo build -p hmd-no-std-check` (and the same for a
//! bare-metal target, see hmd-runtime/README.md) fails if the runtime needs std again.
//!
//! Nothing here allocates and `alloc` is not linked: the kernels must not need it.
//!
//! With the `panic-handler` feature the crate defines a `#[panic_handler]`, as firmware
//! does; the build then fails (E0152, duplicate lang item `panic_impl`) if any crate in
//! the graph links std. Build it alone, so that no other member turns hmd-runtime's `std`
//! feature on: `cargo build -p hmd-no-std-check --features panic-handler`.

#![no_std]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

use hmd_runtime::{
    Chain3C, DualTensor, Hmd, Line, OpwArm, OpwParameters, RawOpwSolution, RawSolution,
};

/// Order 3: pose, velocity, acceleration and jerk.
pub const K: usize = 4;

/// The inverse of the 3C chain given by the flat Plücker coordinates of its three lines
/// (`[direction, moment]` each) at a target tensor (Chain3C::inverse_raw).
pub fn chain3c_inverse(lines: &[[f64; 6]; 3], target: &DualTensor<f64, K>) -> RawSolution<f64, K> {
    let lines = lines.map(|l| Line::new_unchecked([l[0], l[1], l[2]], [l[3], l[4], l[5]]));
    Chain3C::new_unchecked(lines).inverse_raw(target)
}

/// The same kernel at `f32`, as a single-precision controller would call it.
pub fn chain3c_inverse_f32(
    lines: &[[f32; 6]; 3],
    target: &DualTensor<f32, K>,
) -> RawSolution<f32, K> {
    let lines = lines.map(|l| Line::new_unchecked([l[0], l[1], l[2]], [l[3], l[4], l[5]]));
    Chain3C::new_unchecked(lines).inverse_raw(target)
}

/// The inverse of an OPW arm (parameters `[a1, a2, b, c1, c2, c3, c4]`, zero offsets,
/// sign corrections +1) at a target tensor (OpwArm::inverse_raw).
pub fn opw_inverse(params: [f64; 7], target: &DualTensor<f64, K>) -> RawOpwSolution<f64, K> {
    let [a1, a2, b, c1, c2, c3, c4] = params;
    let params = OpwParameters {
        a1,
        a2,
        b,
        c1,
        c2,
        c3,
        c4,
    };
    OpwArm::new_unchecked(params, [0.0; 6], [1.0; 6]).inverse_raw(target)
}

/// Forward kinematics of the chain (Chain3C::forward_tensor), e.g. to check a result.
pub fn chain3c_forward(lines: &[[f64; 6]; 3], joints: &[Hmd<f64, K>; 3]) -> DualTensor<f64, K> {
    let lines = lines.map(|l| Line::new_unchecked([l[0], l[1], l[2]], [l[3], l[4], l[5]]));
    Chain3C::new_unchecked(lines).forward_tensor(joints)
}

/// The firmware's panic handler (with the `panic-handler` feature): halt.
#[cfg(feature = "panic-handler")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}
