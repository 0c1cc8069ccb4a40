//! A firmware module for a controller with a single-precision FPU (Cortex-M4F/M33): the
//! paper's arm at order 2 in `f32` from `#[chain3c(scalar = f32)]`, and the per-tick
//! step a velocity-controlled drive needs: follow the valid IK branch nearest to the
//! measured joints and return the joint rates.
//!
//! The crate is `#![no_std]` and allocation-free, and so is everything it links: the
//! generated kernels call the elementary functions through `hmd_runtime::Real`, and
//! `hmd-runtime` is a dependency without its `std` feature (libm's `sqrtf`, `sinf`, ...).
//! A binary for a target needs its own `#[panic_handler]`; a library does not. With the
//! `panic-handler` feature the crate defines one, and its build fails (E0152, duplicate
//! lang item `panic_impl`) if anything it links links std:
//! `cargo build -p hmd-embedded-f32 --features panic-handler`.
//!
//! ```
//! use hmd_embedded_f32::{step, Arm};
//! let motion = [0.3f32, 0.1, 0.0, 0.0, 0.0, 0.0, // joint 1: re[0..3], du[0..3]
//!               0.5, -0.2, 0.0, 0.1, 0.0, 0.0,
//!               0.7, 0.3, 0.0, 0.2, 0.05, 0.0];
//! let mut target = [0.0f32; Arm::TARGET_LEN];
//! Arm::fk_flat(&motion, &mut target);
//! let s = step(&target, &[0.3, 0.5, 0.7]).expect("a valid branch");
//! assert!((s.rates[0] - 0.1).abs() < 1e-3);
//! ```

#![no_std]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

use hmd_runtime::Real;

/// The arm of the paper's example (Fig. 1, moment of u2 corrected, see ERRATA.md), order
/// 2 (position, velocity, acceleration), `f32` kernels with `f32` status tolerances.
#[hmd_macros::chain3c(
    order = 2,
    scalar = f32,
    joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
    joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476],
          moment = [0.35355339059327373, 0.0, -0.35355339059327373]),
    joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0],
          point = [0.0, 0.0, 1.4142135623730951]),
)]
pub struct Arm;

/// The result of one control tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The branch followed (0 primary, 1 secondary).
    pub branch: usize,
    /// Joint rates `[alpha1', d1', alpha2', d2', alpha3', d3']` (rad/s and length/s in
    /// the target's time unit).
    pub rates: [f32; 6],
    /// Joint positions `[alpha1, d1, alpha2, d2, alpha3, d3]` of the branch.
    pub positions: [f32; 6],
}

/// Why a tick has no joint command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepError {
    /// Neither branch is valid (unreachable, singular, degenerate, not finite, or not
    /// accurate to `hmd_runtime::VALID_TOL_F32` in single precision); the status words.
    NoValidBranch([u32; 2]),
}

/// Angle difference wrapped to (-pi, pi] without std (`atan2(sin d, cos d)`).
fn wrap(d: f32) -> f32 {
    Real::atan2(Real::sin(d), Real::cos(d))
}

/// One tick: the IK of `target` (flat, `Arm::TARGET_LEN` floats), the valid branch whose
/// joint angles are nearest to `measured` (encoder angles of the three joints), and its
/// rates. Fixed time, no allocation.
pub fn step(target: &[f32; Arm::TARGET_LEN], measured: &[f32; 3]) -> Result<Step, StepError> {
    let mut joints = [0.0f32; Arm::JOINTS_LEN];
    let mut status = [0u32; 2];
    Arm::ik_flat(target, &mut joints, &mut status);
    let k = Arm::K;
    let at = |b: usize, j: usize, part: usize, c: usize| joints[((b * 3 + j) * 2 + part) * k + c];
    let mut best: Option<(usize, f32)> = None;
    for (b, s) in status.iter().enumerate() {
        if *s != hmd_runtime::Status::VALID.0 {
            continue;
        }
        let mut dist = 0.0f32;
        for (j, m) in measured.iter().enumerate() {
            let d = wrap(at(b, j, 0, 0) - m);
            dist += d * d;
        }
        if best.is_none_or(|(_, bd)| dist < bd) {
            best = Some((b, dist));
        }
    }
    let (branch, _) = best.ok_or(StepError::NoValidBranch(status))?;
    let mut rates = [0.0f32; 6];
    let mut positions = [0.0f32; 6];
    for j in 0..3 {
        for part in 0..2 {
            // Coefficient 1 is the first derivative (c[1] = x' / 1!).
            rates[2 * j + part] = at(branch, j, part, 1);
            positions[2 * j + part] = at(branch, j, part, 0);
        }
    }
    Ok(Step {
        branch,
        rates,
        positions,
    })
}

/// The firmware's panic handler (with the `panic-handler` feature): halt.
#[cfg(feature = "panic-handler")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmd_runtime::{Chain3C, Hmd, Line, VALID_TOL_F32};

    /// The target of a joint motion by the f64 runtime (independent of the f32 kernels),
    /// rounded to f32; the step recovers the motion's rates at the f32 tolerance.
    #[test]
    fn step_recovers_the_motion_rates() {
        let s = core::f64::consts::FRAC_1_SQRT_2;
        let chain = Chain3C::new([
            Line::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]).unwrap(),
            Line::new([s, 0.0, s], [0.5 * s, 0.0, -0.5 * s]).unwrap(),
            Line::through_point([-s, -s, 0.0], [0.0, 0.0, 2.0 * s]).unwrap(),
        ])
        .unwrap();
        let mut checked = 0;
        for i in 0..20 {
            let t = i as f64 * 0.05;
            let joints: [Hmd<f64, 3>; 3] = core::array::from_fn(|j| {
                let w = 1.0 + j as f64;
                let a = [
                    0.3 + 0.2 * j as f64 + 0.4 * (w * t).sin(),
                    0.4 * w * (w * t).cos(),
                    -0.2 * w * w * (w * t).sin(),
                ];
                let d = [0.1 * j as f64, 0.05, 0.0];
                Hmd::from_coefficients(a, d)
            });
            let tensor = chain.forward_tensor(&joints);
            let mut target = [0.0f32; Arm::TARGET_LEN];
            for (n, h) in tensor.0.iter().flatten().enumerate() {
                for c in 0..3 {
                    target[n * 6 + c] = h.re.c[c] as f32;
                    target[n * 6 + 3 + c] = h.du.c[c] as f32;
                }
            }
            let measured = [0, 1, 2].map(|j| joints[j].re.c[0] as f32);
            let step = step(&target, &measured).expect("the motion stays valid");
            for j in 0..3 {
                let want = [joints[j].re.c[1], joints[j].du.c[1]];
                for (p, w) in want.iter().enumerate() {
                    let got = f64::from(step.rates[2 * j + p]);
                    assert!(
                        (got - w).abs() <= VALID_TOL_F32 * w.abs().max(1.0),
                        "t {t} joint {j} part {p}: {got} vs {w}"
                    );
                }
                let d = f64::from(wrap(step.positions[2 * j] - measured[j]));
                assert!(
                    d.abs() <= VALID_TOL_F32 * 4.0,
                    "the nearest branch is the motion's"
                );
            }
            checked += 1;
        }
        assert_eq!(checked, 20);
    }
}
