//! Proc macros that expand hmd kernels into flattened, branch-free, allocation-free
//! straight-line scalar code at compile time.
//!
//! - [`macro@chain3c`]: the inverse and forward kinematics of a 3C chain for a fixed order,
//!   with the joint axes fixed at compile time (checked against the Main Theorem, errors
//!   on your tokens) or passed at run time.
//! - [`macro@opw`]: the inverse (8 branches) and forward kinematics of an OPW arm (6R,
//!   ortho-parallel basis, spherical wrist) for a fixed order, with the seven lengths,
//!   offsets and sign corrections fixed at compile time (checked, errors on your tokens)
//!   or passed at run time.
//! - [`macro@kernel`]: any function of HMD numbers, dual vectors and dual tensors written
//!   in a small expression language.
//!
//! Both are adapters over the `hmd-codegen` crate: the runtime's generic code
//! (`hmd_runtime`, over `T: Real`) is traced with a symbolic scalar, optimized (constant
//! folding, CSE, dead-code elimination) and emitted as Rust tokens. The generated code
//! refers to `::hmd_runtime::...`, so a crate using these macros depends on `hmd-runtime`
//! and `hmd-macros`.
//!
//! Every mistake is a compile error on the offending token; several mistakes are
//! reported together.

#![warn(missing_docs)]
#![forbid(unsafe_code)]

mod check;
mod errors;
mod expand;
#[cfg(test)]
mod fuzz;
mod interp;
mod opw;
mod parse;
#[cfg(test)]
mod tests;

use proc_macro::TokenStream;

/// The IK and FK kernels of a 3C serial chain, unrolled for one order.
///
/// ```
/// use hmd_runtime::{Hmd, Status};
///
/// /// The arm of the paper's example (Fig. 1, moment of u2 corrected, see ERRATA.md).
/// #[hmd_macros::chain3c(
///     order = 3,
///     joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
///     joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476],
///           moment = [0.35355339059327373, 0.0, -0.35355339059327373]),
///     joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0],
///           point = [0.0, 0.0, 1.4142135623730951]),
/// )]
/// pub struct PaperArm;
///
/// assert_eq!(PaperArm::ORDER, 3);
/// // Joint hyper-states (angle + eps0 translation, Taylor coefficients up to jerk).
/// let joints = [
///     Hmd::<f64, 4>::from_coefficients([0.3, 0.5, 0.1, 0.0], [0.2, -0.2, 0.0, 0.05]),
///     Hmd::from_coefficients([-1.9, 0.3, 0.0, 0.1], [0.1, 0.0, 0.1, 0.0]),
///     Hmd::from_coefficients([0.7, -0.2, 0.2, 0.0], [-0.3, 0.1, 0.0, 0.0]),
/// ];
/// let target = PaperArm::fk(&joints);
/// let solution = PaperArm::ik(&target);
/// // One of the two branches reproduces the joints; both reach the target.
/// for branch in &solution.branches {
///     assert!(branch.status.contains(Status::VALID));
///     assert!(branch.fk_residual < 1e-10);
/// }
///
/// // The flat, allocation-free kernel (DESIGN.md layout, literal lengths).
/// let mut flat_target = [0.0; 72];
/// let mut flat_joints = [0.0; 24];
/// for (j, h) in joints.iter().enumerate() {
///     flat_joints[8 * j..8 * j + 4].copy_from_slice(&h.re.c);
///     flat_joints[8 * j + 4..8 * j + 8].copy_from_slice(&h.du.c);
/// }
/// PaperArm::fk_flat(&flat_joints, &mut flat_target);
/// let mut out = [0.0; 48];
/// let mut status = [0u32; 2];
/// PaperArm::ik_flat(&flat_target, &mut out, &mut status);
/// assert_eq!(status, [15, 15]);
/// ```
///
/// # Attribute
///
/// - `order = N`, N in 0..=10 (required): the highest time derivative carried;
///   K = N + 1 Taylor coefficients.
/// - `joint(direction = [x, y, z], moment = [x, y, z])` or
///   `joint(direction = [x, y, z], point = [x, y, z])`, exactly three, base to tip:
///   the joint lines at the zero configuration (a direction need not be unit; it is
///   normalized and the moment scaled with it). Checked at compile time with
///   `hmd_runtime::Line::new` and `Chain3C::new`: non-zero direction, moment orthogonal
///   to it, and the Main Theorem's `u2 x u1 != 0`, `u2 x u3 != 0`.
/// - `axes = runtime` (instead of the joints): the lines are an argument of every
///   kernel, for a calibrated robot. `axes = constant` is the default.
/// - `scalar = f32` (default `scalar = f64`): single-precision kernels for an FPU
///   without double precision. Every `f64` below becomes `f32` (flat buffers,
///   `Hmd<f32, K>`, `DualTensor<f32, K>`, `Line<f32>`, `AXES`, `chain()`), the arithmetic
///   is `f32`, constants are folded in `f64` and rounded once, and the status uses f32's
///   epsilon and `hmd_runtime::VALID_TOL_F32` (a valid branch is accurate to 1e-3
///   relative). `ik()` (its `Solution` is an `f64` type) is not generated: use `ik_raw`
///   and `ik_error_flat`.
/// - `tracked = true` (default `false`): also generate `ik_tracked_flat(target, joints,
///   status, error)`, its batch `ik_tracked_many`, and (f64) `ik_tracked(&DualTensor) ->
///   Solution<K>`: the inverse with a running error bound (`Chain3C::inverse_tracked`),
///   whose status rejects far fewer accurate branches than `ik`'s conditioning rule (the
///   project README's "Honest status"), at about 4.5 times `ik_flat`'s operations and
///   compile time.
/// - `lanes = false` (default `true` with Rust 1.89 or later, `false` before:
///   `hmd_runtime::HAS_LANES`): the batch kernels (`ik_many`, ...) without SIMD lanes, a
///   loop over the single call. With lanes (f64 kernels, x86-64, optimized builds: without
///   `debug_assertions` the unoptimized vector code would be slower than the loop) they
///   run the body on 8 lanes (AVX-512) or 4 (AVX2 + FMA) when the CPU has them
///   (`hmd_runtime::lanes`, chosen at run time, capped by `hmd_runtime::limit_x86_level`),
///   about 4-5 times faster per target, an
///   item agreeing with the single call to rounding (status words identical unless a
///   last-bit difference crosses a threshold, valid coefficients within 1e-10 relative:
///   only `sin`, `cos` and `atan2` differ, by at most
///   2 ulps); without, bit for bit. Lanes about double the kernels' compile time.
/// - `lanes_in_debug = true` (default `false`, needs the lanes): compile and call the
///   lanes in every build, also with `debug_assertions`: for dev profiles with
///   `opt-level` 1 or more (unoptimized, the vector code is slower than the loop and its
///   frames can overflow a thread's stack at high orders). `hmd emit-rust
///   --lanes-in-debug` is the same option.
///
/// The kernels call `sqrt`, `sin`, `cos` and `atan2` through `hmd_runtime::Real`, so they
/// build in a `#![no_std]` crate (examples/embedded-f32).
///
/// # Generated items (K = order + 1)
///
/// On `impl Struct`: `ORDER`, `K`, `TARGET_LEN` (18K), `JOINTS_LEN` (12K),
/// `FK_JOINTS_LEN` (6K) and
///
/// - `ik_flat(target: &[f64; 18K], joints: &mut [f64; 12K], status: &mut [u32; 2])`:
///   DESIGN.md's flat layout (target row major, each entry `[re[0..K], du[0..K]]`;
///   joints 2 branches x 3 joints x 2K, branch 0 the primary solution; status bits
///   1 REACHABLE, 2 REGULAR, 4 NONDEGENERATE, 8 FINITE);
/// - `fk_flat(joints: &[f64; 6K], target: &mut [f64; 18K])`;
/// - `ik_raw(&DualTensor<f64, K>) -> ([[Hmd<f64, K>; 3]; 2], [Status; 2])`,
///   `ik(&DualTensor<f64, K>) -> Solution<K>` (with FK residuals, like
///   `Chain3C::inverse`), `fk(&[Hmd<f64, K>; 3]) -> DualTensor<f64, K>`;
/// - constant axes: `AXES: [[f64; 6]; 3]`, `lines()`, `chain()`;
/// - runtime axes: every function takes the lines first, `&[f64; 18]` in the flat ones
///   (3 x `[direction, moment]`, see `axes_flat`) and `&[Line<f64>; 3]` in the typed
///   ones. Build them with `Chain3C::new`, or check flat axes with the branch-free
///   `check_axes_flat` / `axes_valid`, which say what is wrong; the IK also tests the
///   axis conditions in its status, and with axes that fail them no branch is valid.
///
/// ```
/// use hmd_runtime::{Chain3C, Hmd, Line, Status};
///
/// #[hmd_macros::chain3c(order = 2, axes = runtime)]
/// pub struct Calibrated;
///
/// let chain = Chain3C::new([
///     Line::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0])?,
///     Line::through_point([0.0, 1.0, 0.0], [0.5, 0.0, 0.0])?,
///     Line::new([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])?,
/// ])?;
/// let joints = [
///     Hmd::<f64, 3>::from_coefficients([0.4, 0.1, 0.0], [0.1, 0.0, 0.0]),
///     Hmd::from_coefficients([0.9, -0.3, 0.1], [0.0, 0.2, 0.0]),
///     Hmd::from_coefficients([-0.5, 0.0, 0.2], [0.3, 0.0, 0.1]),
/// ];
/// let target = Calibrated::fk(chain.lines(), &joints);
/// assert!(Calibrated::axes_valid(chain.lines()));
/// let (branches, status) = Calibrated::ik_raw(chain.lines(), &target);
/// assert!(status[0].is_valid() && status[1].is_valid());
/// let _ = branches;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[proc_macro_attribute]
pub fn chain3c(attr: TokenStream, item: TokenStream) -> TokenStream {
    expand::chain3c(attr.into(), item.into()).into()
}

/// The IK (all 8 branches) and FK kernels of an OPW arm, unrolled for one order.
///
/// ```
/// use hmd_runtime::{Hmd, Status};
///
/// /// The KUKA KR6 R700 sixx (metres), as in `examples/kuka_kr6_r700_sixx.toml`.
/// #[hmd_macros::opw(
///     order = 2,
///     a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
///     offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0],
///     sign_corrections = [-1, 1, 1, -1, 1, -1],
/// )]
/// pub struct Kr6;
///
/// let q: [Hmd<f64, 3>; 6] = [0.3, -0.5, 0.7, 0.2, 0.9, -1.1]
///     .map(|a| Hmd::from_coefficients([a, 0.2, -0.05], [0.0; 3]));
/// let target = Kr6::arm().forward(&q); // the flange's hyper-state
/// let solution = Kr6::ik(&target);
/// // Slot 0 (front shoulder, elbow up, no wrist flip) is the generating configuration.
/// let b = &solution.branches[0];
/// assert!(b.status.contains(Status::VALID) && b.fk_residual < 1e-12);
/// assert!((b.joints[4].re.c[1] - 0.2).abs() < 1e-12);
/// // Flat kernels: target 18K, joints 8 x 6 x K, 8 status words.
/// let mut joints = [0.0; 144];
/// let mut status = [0u32; 8];
/// let flat: Vec<f64> = target.tensor().0.iter().flatten()
///     .flat_map(|h| h.re.c.into_iter().chain(h.du.c)).collect();
/// Kr6::ik_flat(flat.as_slice().try_into().unwrap(), &mut joints, &mut status);
/// assert_eq!(status[0], 15);
/// // Each slot's error estimate: at most 1e-9 exactly where the slot is valid.
/// let mut error = [0.0; 8];
/// Kr6::ik_error_flat(flat.as_slice().try_into().unwrap(), &mut error);
/// assert!(error[0] <= 1e-9 && error[0] == b.error_estimate);
/// ```
///
/// # Attribute
///
/// - `order = N`, N in 0..=10 (required).
/// - `a1 = .., a2 = .., b = .., c1 = .., c2 = .., c3 = .., c4 = ..` (all seven required,
///   number literals in one unit): the lengths of Brandstötter et al. (2014), checked at
///   compile time with `hmd_runtime::OpwArm::new` (finite, `c2 > 0`,
///   `sqrt(a2^2 + c3^2) > 0`).
/// - `offsets = [..]` (6 numbers, rad; default zeros) and `sign_corrections = [..]` (6 of
///   `1` / `-1`; default all `1`): model angle `q = sign * joint - offset`.
/// - `params = runtime` (instead of the lengths, offsets and signs): the parameters are
///   the first argument of every kernel, `&[f64; 19]` flat (see `params_flat`) or
///   `&OpwArm<f64>` typed, for a calibrated arm (build it with `OpwArm::new`, or check
///   flat ones with `check_params_flat`, which say what is wrong; the IK also tests c2, kappa and the signs in its status, and with
///   parameters that fail them no branch is valid).
/// - `scalar = f64` only: the OPW status tolerances are those of f64 (no `f32` kernels).
/// - `tracked = true` (default `false`): also generate `ik_tracked_flat(target, joints,
///   status, error)`, its batch `ik_tracked_many` (and `_par`), and `ik_tracked(&HyperState<K>)
///   -> OpwSolution<K>`: the inverse with a running error bound
///   (`hmd_runtime::OpwArm::inverse_tracked`), whose status rejects far fewer accurate
///   branches near a singularity than `ik`'s conditioning rule, at about 4.5 times the
///   operations and compile time.
/// - `lanes = false`, `lanes_in_debug = true`: the batch kernels' SIMD lanes, as for
///   [`macro@chain3c`] (default: lanes in optimized builds, Rust 1.89 or later).
///
/// # Generated items (K = order + 1)
///
/// On `impl Struct`: `ORDER`, `K`, `TARGET_LEN` (18K), `JOINTS_LEN` (48K), `STATUS_LEN`
/// (8), `FK_JOINTS_LEN` (6K) and
///
/// - `ik_flat(target: &[f64; 18K], joints: &mut [f64; 48K], status: &mut [u32; 8])`:
///   joints 8 branches x 6 joints x K angle coefficients, branch slot
///   `4 * shoulder + 2 * elbow + wrist` as `hmd_runtime::OpwArm`; status bits
///   1 REACHABLE, 2 REGULAR, 4 NONDEGENERATE, 8 FINITE;
/// - `fk_flat(joints: &[f64; 6K], target: &mut [f64; 18K])`;
/// - `ik_error_flat(target: &[f64; 18K], error: &mut [f64; 8])`: each slot's error
///   estimate (`hmd_runtime::OpwArm::error_estimates_raw`, compiled), at most 1e-9
///   exactly on the valid slots among the FINITE ones;
/// - `ik_many`, `fk_many`, `ik_error_many` over slices of those arrays (lengths checked,
///   `hmd_runtime::BatchLengthError`) and their `_par` (with std);
/// - `ik_raw(&DualTensor<f64, K>) -> ([[Hmd<f64, K>; 6]; 8], [Status; 8])`,
///   `ik(&HyperState<K>) -> OpwSolution<K>` (like `OpwArm::inverse`, error estimates by
///   `ik_error_flat`, residuals by the generated FK), `fk(&[Hmd<f64, K>; 6]) ->
///   DualTensor<f64, K>`;
/// - constant parameters: `PARAMETERS`, `OFFSETS` (wrapped into (-pi, pi]),
///   `SIGN_CORRECTIONS`, `arm()`;
/// - runtime parameters: `PARAMS_LEN` (19), `params_flat(&OpwArm<f64>) -> [f64; 19]`,
///   `check_params_flat(params: &[f64; 19], flags: &mut [u32; 1])`: the conditions of
///   `OpwArm::new` compiled (`hmd_runtime::opw_params_flags`), `flags[0] = 15` when they
///   hold, a bit not set naming the one that fails (1 finite, 2 c2, 4 forearm, 8 signs).
#[proc_macro_attribute]
pub fn opw(attr: TokenStream, item: TokenStream) -> TokenStream {
    opw::opw(attr.into(), item.into()).into()
}

/// A function of HMD numbers expanded into straight-line scalar code.
///
/// ```
/// use hmd_runtime::{DualVector, Hmd};
///
/// /// Speed and unit direction of a velocity-carrying dual vector.
/// #[hmd_macros::kernel(order = 2)]
/// pub fn speed_and_heading(v: &DualVector, gain: f64) -> (Hmd, DualVector) {
///     let speed = norm(v);
///     let heading = v / speed;
///     (speed * gain, heading)
/// }
///
/// let h = |x: f64| Hmd::<f64, 3>::from_coefficients([x, 0.5, 0.1], [0.0, 0.2, 0.0]);
/// let v = DualVector([h(3.0), h(4.0), h(0.0)]);
/// let (s, u) = speed_and_heading(&v, 2.0);
/// // The same expression on the runtime's types.
/// let n = v.dot(&v).sqrt();
/// assert!((s.re.c[0] - 10.0).abs() < 1e-12);
/// assert!((s.re.c[1] - n.re.c[1] * 2.0).abs() < 1e-12);
/// assert!((u.0[0].re.c[0] - 0.6).abs() < 1e-12);
/// ```
///
/// # Signature
///
/// Parameters and result are written with the bare type names `Hmd`, `DualVector`,
/// `DualTensor`, `Line` (parameters only) and `f64`, by value or by reference (`&T`);
/// results may be tuples. The macro rewrites them to `::hmd_runtime::Hmd<f64, K>`,
/// `DualVector<f64, K>`, `DualTensor<f64, K>`, `Line<f64>` with K = order + 1
/// (`Hmd<f64, 3>` spelled out is accepted when it agrees with `order`).
///
/// # Body: the kernel language
///
/// - `let x = ...;`, `let (s, c) = ...;` (immutable bindings, shadowing allowed);
/// - `+ - * /` and unary `-`: between values of one type (`f64` mixes with `Hmd`),
///   a `DualVector` or `DualTensor` scaled by an `Hmd` or `f64`, `DualTensor * DualTensor`,
///   `DualTensor * DualVector`;
/// - functions, callable as `f(x, y)` or `x.f(y)` (`&` on arguments is allowed):
///   `sin cos tan sin_cos sqrt exp ln atan atan2 recip powi(x, n literal)`,
///   `abs min max` (f64), `real(x)` (value re\[0\]), `hmd(re, du)` (dual constant),
///   `dot cross triple outer skew norm transpose vector(x, y, z)
///   tensor(row0, row1, row2) identity()`, `screw(line, angle)` (Eq. 17),
///   `image(line, t)`, `to_vector(line)`, and the runtime's method names `scale mul_hmd
///   div_hmd mul_tensor mul_vector`;
/// - number literals, `PI`, `TAU`, `E` (and `std::f64::consts::*`), `v[i]`, `t[i]`
///   (row), `t[i][j]` with literal indices, tuples and `.0` fields;
/// - the final expression (no `;`) is the result.
///
/// Anything else (`if`, `match`, loops, closures, macros, assignment, unknown functions,
/// wrong arity, type mismatches such as `DualVector + Hmd`) is a compile error on the
/// offending token saying what is allowed instead.
///
/// The body is interpreted at expansion time over symbolic values with the runtime's
/// own generic methods, so the generated code is exactly what the runtime computes,
/// flattened into straight-line `f64` arithmetic.
#[proc_macro_attribute]
pub fn kernel(attr: TokenStream, item: TokenStream) -> TokenStream {
    expand::kernel(attr.into(), item.into()).into()
}
