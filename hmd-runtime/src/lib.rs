//! Hyper-multidual (HMD) numbers and the closed-form inverse kinematics of 3C serial
//! chains on the hyper-state: pose, velocity, acceleration, jerk, ... solved at once.
//!
//! The paper's example (Fig. 1, with the corrected moment of u2, see ERRATA.md):
//!
//! ```
//! use hmd_runtime::{Chain3C, DualTensor, Hmd, HyperState, Line};
//!
//! let s = core::f64::consts::FRAC_1_SQRT_2;
//! let chain = Chain3C::new([
//!     Line::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0])?,
//!     Line::new([s, 0.0, s], [0.5 * s, 0.0, -0.5 * s])?,
//!     Line::new([-s, -s, 0.0], [1.0, -1.0, 0.0])?,
//! ])?;
//! // The target of Fig. 1 as Taylor coefficients (re: eps^0..eps^3, du: eps0 eps^0..eps^3).
//! let h = |re: [f64; 4], du: [f64; 4]| Hmd::<f64, 4>::from_coefficients(re, du);
//! let target = HyperState::from_tensor(DualTensor([
//!     [h([1., 0., 0., 0.], [0., 0., 0., -6.]), h([0., 0., 0., 3.], [0., 0., 18., 0.]), h([0., 0., 1., 0.], [0., 6., 0., -35.])],
//!     [h([0., 0., 0., 3.], [0., 0., 19., 0.]), h([1., 0., -18., 0.], [0., -6., 0., 30.]), h([0., -6., 0., 36.], [-1., 0., 17., -1.])],
//!     [h([0., 0., -1., 0.], [0., -6., 0., 38.]), h([0., 6., 0., -36.], [1., 0., -17., 1.]), h([1., 0., -18., 0.], [0., -6., 0., 24.])],
//! ]))?;
//! let solution = chain.inverse(&target);
//! let primary = &solution.branches[0];
//! assert!(primary.status.is_valid());
//! assert!(primary.fk_residual < 1e-12);
//! // alpha2 of the primary solution (Fig. 2): -1.910633236 + 4.242640687 eps^3 + eps0 (...)
//! assert!((primary.joints[1].re.c[0] + 1.910633236).abs() < 1e-9);
//! assert!((primary.joints[1].re.c[3] - 4.242640687).abs() < 1e-9);
//! // Table 1 reads time derivatives: alpha1' = 6 rad/s, d1' = -12 mm/s.
//! let (alpha1, d1) = primary.joints[0].derivatives();
//! assert!((alpha1[1] - 6.0).abs() < 1e-9 && (d1[1] + 12.0).abs() < 1e-9);
//! println!("alpha1 = {}", primary.joints[0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! A branch reported valid ([`Status::VALID`]) is accurate: every coefficient within
//! [`VALID_TOL`] `* max(1, |x|)` of the exact solution for the given target, by an error
//! bound from the conditioning and the order ([`Branch::error_estimate`],
//! [`Chain3C::inverse_raw`]); near the singular or degenerate sets high orders are
//! reported invalid (REGULAR or NONDEGENERATE cleared) rather than wrong. The same holds
//! for OPW arms ([`OpwArm`], [`OPW_ACCURACY`], [`OpwBranch::error_estimate`]).
//!
//! Every algorithm is generic over [`Real`], so the same code runs over `f64`, `f32` and
//! the symbolic scalar of the `hmd-codegen` crate, which traces it into straight-line kernels.
//! Nothing here allocates: numbers, vectors and tensors are fixed-size arrays.
//!
//! # Without the standard library
//!
//! The crate is `#![no_std]`; its default feature `std` links the standard library and
//! takes the float functions of [`Real`] for `f64` and `f32` (`sqrt`, `sin`, `cos`,
//! `atan2`, `exp`, `ln`, `abs`) from std's inherent methods. With
//! `default-features = false` it needs only `core` and takes them from the
//! [`libm`](https://docs.rs/libm) crate (nalgebra likewise, through its `libm` feature),
//! for firmware and other targets without std:
//!
//! ```toml
//! hmd-runtime = { version = "0.1", default-features = false }
//! ```
//!
//! The API is the same in both builds; nothing in it allocates, and the error types
//! implement `core::error::Error` in both. The re-exported [`nalgebra`] has its `libm` and
//! `macros` features, and `std` with this crate's. The results can differ in the last unit in
//! the last place between the two builds, because libm's functions are not the platform's
//! (std's): a function value by up to 1 ulp (measured on x86_64, `sqrt` identical), which
//! the IK's conditioning may amplify like any rounding error. The tolerance constants and
//! the printed form (`Display`) are the same; `opw_min_conditioning` is a `powf` and may
//! differ by an ulp too.

#![no_std]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

// The library itself uses only `core`; unit tests are std binaries either way.
#[cfg(any(feature = "std", test))]
extern crate std;

mod axes;
mod chain;
mod cpu;
mod hmd;
mod hyper_state;
#[cfg(hmd_lanes)]
pub mod lanes;

/// Whether this build of the crate has its module `lanes`: compiled by Rust 1.89
/// or later (safe `#[target_feature]` functions and the AVX-512 intrinsics). The code
/// generators emit the Rust batch kernels on SIMD lanes by default only when it is true,
/// so a build with an older compiler gets the loop over the single call instead of an
/// error.
pub const HAS_LANES: bool = cfg!(hmd_lanes);
mod line;
mod multidual;
mod opw;
mod real;
mod status;
mod tensor;
mod tracked;

pub use axes::{
    axes_flags, unit_line_error, AxisMeasures, AXES_U1_U2, AXES_U2_U3, AXES_UNIT, AXES_VALID,
    AXIS_PARALLEL_TOL, UNIT_LINE_TOL, UNIT_LINE_TOL_F32,
};
pub use chain::{
    residual, valid_tol, Branch, Chain3C, ChainError, Conditioning, RawSolution, Solution,
    ERROR_GAIN_ANGLE, ERROR_GAIN_HIGH_ORDER, ERROR_GAIN_TRANSLATION, ERROR_LENGTH_SCALE,
    ERROR_PARALLEL_SINE, NONDEGENERATE_TOL, REACHABLE_TOL, REGULAR_TOL, VALID_TOL, VALID_TOL_F32,
};
pub use cpu::{limit_x86_level, x86_level};
pub use hmd::Hmd;
pub use hyper_state::{HyperState, Invariants, TargetError, ORTHOGONALITY_TOL};
pub use line::{Line, LineError, LINE_ORTHOGONALITY_TOL};
pub use multidual::Multidual;
pub use nalgebra;
pub use opw::{
    opw_branch_error_estimates, opw_min_conditioning, opw_params_flags, OpwArm, OpwBranch,
    OpwConditioning, OpwError, OpwIkError, OpwParameter, OpwParameters, OpwSolution,
    RawOpwSolution, OPW_ACCURACY, OPW_ERROR_GAIN, OPW_LENGTH_TOL, OPW_MAX_LENGTH, OPW_PARAMS_C2,
    OPW_PARAMS_FINITE, OPW_PARAMS_FOREARM, OPW_PARAMS_SIGNS, OPW_PARAMS_VALID, OPW_REACHABLE_TOL,
};
pub use real::Real;
pub use status::{BatchLengthError, IkError, LengthError, Status};
pub use tensor::{DualTensor, DualVector};
pub use tracked::Tracked;

/// The largest supported number of coefficients in the generators (order 10).
pub const MAX_ORDER: usize = 10;

/// Reads one HMD number from its flat layout `[re[0..K], du[0..K]]`.
pub(crate) fn hmd_from_flat<T: Real, const K: usize>(flat: &[T]) -> Hmd<T, K> {
    let mut h = Hmd::zero();
    h.re.c.copy_from_slice(&flat[..K]);
    h.du.c.copy_from_slice(&flat[K..2 * K]);
    h
}

/// `std::thread`, for the thread-parallel batch entry points of generated kernels (which
/// may sit in a `no_std` crate).
#[cfg(feature = "std")]
#[doc(hidden)]
pub use std::thread as __thread;

/// Expands to its tokens when hmd-runtime has the `std` feature, to nothing without it: the
/// generated kernels wrap their thread-parallel batch entry points (`ik_many_par`) in it, so
/// that the same generated code builds in `no_std` crates.
#[cfg(feature = "std")]
#[doc(hidden)]
#[macro_export]
macro_rules! __if_std {
    ($($t:tt)*) => { $($t)* };
}

/// Expands to its tokens when hmd-runtime has the `std` feature, to nothing without it.
#[cfg(not(feature = "std"))]
#[doc(hidden)]
#[macro_export]
macro_rules! __if_std {
    ($($t:tt)*) => {};
}
