//! Industrial 6R arms with an ortho-parallel basis and a spherical wrist (OPW class,
//! Brandstötter, Angerer and Hofbaur 2014): forward kinematics on the hyper-state and the
//! closed-form inverse of all 8 branches, evaluated in multidual arithmetic, branch-free.
//!
//! Conventions, branch slots and status rules: see [`OpwArm`].

#[cfg(feature = "std")]
use crate::chain::{par_chunks, par_map};
use crate::real::f64_fns;
use crate::{
    residual, valid_tol, BatchLengthError, DualTensor, Hmd, HyperState, LengthError, Line,
    Multidual, Real, Status, Tracked,
};
use core::f64::consts::PI;
use core::fmt;

/// REACHABLE is set when the square-root arguments are `>= -OPW_REACHABLE_TOL` times
/// their scale (`(|a1| + c2 + kappa)^2` and `(2 c2 kappa)^2`) on real parts.
pub const OPW_REACHABLE_TOL: f64 = 1e-12;
/// The relative accuracy that a valid OPW branch guarantees for each joint coefficient
/// (relative to `max(1, |value|)`), for targets with coefficients of order 1.
pub const OPW_ACCURACY: f64 = 1e-9;
/// Error gain of the order-aware rule: coefficient k of a joint is within
/// `OPW_ERROR_GAIN * eps / m^(k+1)` (measured with the tests' sweeps, with margin).
pub const OPW_ERROR_GAIN: f64 = 50.0;
/// Smallest relative length accepted for `c2` and `kappa = |(a2, c3)|`, relative to the
/// sum of the absolute lengths.
pub const OPW_LENGTH_TOL: f64 = 1e-9;
/// Largest sum of the seven lengths' magnitudes accepted (in the arm's unit): the inverse
/// squares lengths twice (the elbow triangle's `W = 4 c2^2 kappa^2 - B^2`), which overflows
/// beyond about 1e76; no arm comes near the limit in any unit.
pub const OPW_MAX_LENGTH: f64 = 1e50;

/// The smallest conditioning measure `m` (REGULAR, NONDEGENERATE) accepted at order
/// `n`: `(OPW_ERROR_GAIN eps / OPW_ACCURACY)^(1 / (n + 1))`.
pub fn opw_min_conditioning(order: usize) -> f64 {
    min_conditioning(order, f64::EPSILON)
}

/// [`opw_min_conditioning`] for a computation whose machine epsilon is `eps`, against
/// its tolerance [`valid_tol`]: `OPW_ACCURACY` (1e-9) for f64, `VALID_TOL_F32` (1e-3)
/// for an `OpwArm<f32>` (0.006 at order 0, 0.28 at order 3).
fn min_conditioning(order: usize, eps: f64) -> f64 {
    f64_fns::powf(
        OPW_ERROR_GAIN * eps / accuracy(eps),
        1.0 / (order as f64 + 1.0),
    )
}

/// The accuracy a valid branch guarantees for a computation whose machine epsilon is
/// `eps`: [`OPW_ACCURACY`] for f64, [`valid_tol`] (`VALID_TOL_F32`) for f32.
fn accuracy(eps: f64) -> f64 {
    if eps <= f64::EPSILON {
        OPW_ACCURACY
    } else {
        valid_tol(eps)
    }
}

/// [`OpwConditioning::error_estimate`] over any [`Real`], branch-free (the compiled
/// `ik_error` kernels trace it): `accuracy (t / m)^(order + 1)` with `m = min(arm, arm
/// wrist)` and `t` the order's smallest accepted measure for `T::epsilon()`; at least the
/// next number of `T` above the accuracy where `t < m` fails, infinite where a measure is
/// not positive and finite (0, negative, NaN or infinite). Branch-free in the emitted
/// code: no select and no `min` (rustc made branches of both in the AVX2 copy of a
/// kernel), only comparisons as 0/1 factors and `max`.
fn error_estimate_of<T: Real>(arm: T, wrist: T, order: usize) -> T {
    let eps = T::epsilon();
    let zero = T::zero();
    let accuracy = accuracy(eps);
    let t = T::from_f64(min_conditioning(order, eps));
    let arm_wrist = wrist * arm;
    // 0 where either measure is 0, negative or NaN (`lt_flag` is 0 on NaN), or infinite.
    let positive = zero.lt_flag(arm) * zero.lt_flag(arm_wrist) * (arm * arm_wrist).finite_flag();
    // m = min(arm, arm wrist) by a flag, exactly (x 1 and x 0 are exact, and both are
    // finite where `positive`).
    let wrist_less = arm_wrist.lt_flag(arm);
    let m = wrist_less * arm_wrist + (T::one() - wrist_less) * arm;
    // Products of factors <= 1 stay <= 1 under rounding (and >= 1 for factors >= 1), so
    // the comparison with the accuracy agrees with `t < m`.
    let r = t / m;
    let mut p = T::one();
    for _ in 0..=order {
        p *= r;
    }
    let e = T::from_f64(accuracy) * p;
    // Where `t < m` fails, the next number of T above the accuracy at least, so that the
    // estimate says the status rule failed even where `t / m` rounds to 1. Without a
    // select (LLVM makes branches of selects on combined flags): `e` is positive where
    // `m` is, so `max(e, 0)` is `e`.
    let above = T::from_f64(if eps <= f64::EPSILON {
        f64::from_bits(accuracy.to_bits() + 1)
    } else {
        f64::from(f32::from_bits((accuracy as f32).to_bits() + 1))
    });
    let e = e.max((T::one() - t.lt_flag(m)) * above);
    e.max(infinite_unless(positive))
}

/// `0` where `flag` is 1, `+inf` where it is 0 (`(1 - flag) / flag`), branch-free: the
/// `max` of a nonnegative estimate with it is the estimate, or infinite.
fn infinite_unless<T: Real>(flag: T) -> T {
    (T::one() - flag) / flag
}

/// The seven lengths of an OPW arm (Brandstötter et al. 2014, Fig. 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwParameters<T> {
    /// Offset of joint 2 from joint 1 along x.
    pub a1: T,
    /// Offset of the wrist centre from joint 3 along x (often negative).
    pub a2: T,
    /// Lateral offset along y.
    pub b: T,
    /// Height of joint 2 above the base.
    pub c1: T,
    /// Length from joint 2 to joint 3.
    pub c2: T,
    /// Length from joint 3 to the wrist centre along z.
    pub c3: T,
    /// Length from the wrist centre to the flange.
    pub c4: T,
}

impl<T: Copy> OpwParameters<T> {
    /// The seven lengths, each through `f` (to another scalar type, say).
    pub fn map<U>(&self, f: impl Fn(T) -> U) -> OpwParameters<U> {
        OpwParameters {
            a1: f(self.a1),
            a2: f(self.a2),
            b: f(self.b),
            c1: f(self.c1),
            c2: f(self.c2),
            c3: f(self.c3),
            c4: f(self.c4),
        }
    }
}

impl<T: Real> OpwParameters<T> {
    /// [`OPW_LENGTH_TOL`] times the sum of the lengths' magnitudes: c2 and
    /// `kappa = |(a2, c3)|` must exceed it ([`OpwArm::new`], and the inverse's status).
    fn min_length(&self) -> T {
        T::from_f64(OPW_LENGTH_TOL) * self.total_length()
    }

    /// The sum of the seven lengths' magnitudes.
    fn total_length(&self) -> T {
        self.a1.abs()
            + self.a2.abs()
            + self.b.abs()
            + self.c1.abs()
            + self.c2.abs()
            + self.c3.abs()
            + self.c4.abs()
    }

    /// 1 where [`Self::total_length`] is at most [`OPW_MAX_LENGTH`] (else 0; NaN fails).
    fn total_length_flag(&self) -> T {
        self.total_length().le_flag(T::from_f64(OPW_MAX_LENGTH))
    }

    /// 1 where `c2`, and where `kappa = |(a2, c3)|` (given: the inverse has it), exceed
    /// [`Self::min_length`] (else 0; NaN fails), branch-free: the length conditions of
    /// [`OpwArm::new`] (with [`Self::total_length_flag`]).
    fn length_flags(&self, kappa: T) -> (T, T) {
        let min = self.min_length();
        (min.lt_flag(self.c2), min.lt_flag(kappa))
    }
}

/// 1 when every sign correction is exactly +1 or -1, else 0 (branch-free).
fn signs_flag<T: Real>(signs: &[T; 6]) -> T {
    let mut ok = T::one();
    for &s in signs {
        ok *= (s * s - T::one()).abs().le_flag(T::zero());
    }
    ok
}

/// Bit of [`opw_params_flags`]: every one of the 19 values is finite, and the seven
/// lengths' magnitudes sum to at most [`OPW_MAX_LENGTH`].
pub const OPW_PARAMS_FINITE: u32 = 1;
/// Bit of [`opw_params_flags`]: `c2` exceeds [`OPW_LENGTH_TOL`] times the sum of the
/// lengths' magnitudes.
pub const OPW_PARAMS_C2: u32 = 2;
/// Bit of [`opw_params_flags`]: `kappa = sqrt(a2^2 + c3^2)` exceeds the same.
pub const OPW_PARAMS_FOREARM: u32 = 4;
/// Bit of [`opw_params_flags`]: every sign correction is +1 or -1.
pub const OPW_PARAMS_SIGNS: u32 = 8;
/// [`opw_params_flags`] of parameters that [`OpwArm::new`] accepts.
pub const OPW_PARAMS_VALID: u32 =
    OPW_PARAMS_FINITE | OPW_PARAMS_C2 | OPW_PARAMS_FOREARM | OPW_PARAMS_SIGNS;

/// The conditions of [`OpwArm::new`] on a flat parameter vector `[a1, a2, b, c1, c2, c3,
/// c4, offset[6], sign_correction[6]]` (the runtime parameters of a compiled OPW kernel),
/// branch-free, as bits: [`OPW_PARAMS_FINITE`] + [`OPW_PARAMS_C2`] +
/// [`OPW_PARAMS_FOREARM`] + [`OPW_PARAMS_SIGNS`], [`OPW_PARAMS_VALID`] when they make an
/// arm the inverse applies to. A bit that is not set names what is wrong; the inverse
/// tests the last three too (no branch is valid where they fail), a non-finite value
/// makes the outputs non-finite. Offsets outside (-pi, pi] are not an error here
/// (`OpwArm::new` wraps them, the inverse wraps every angle).
///
/// ```
/// use hmd_runtime::{opw_params_flags, OPW_PARAMS_C2, OPW_PARAMS_VALID};
///
/// let mut kr6 = [0.025, -0.035, 0.0, 0.4, 0.315, 0.365, 0.08, 0.0, -1.5707963267948966,
///     0.0, 0.0, 0.0, 0.0, -1.0, 1.0, 1.0, -1.0, 1.0, -1.0];
/// assert_eq!(opw_params_flags(&kr6) as u32, OPW_PARAMS_VALID);
/// kr6[4] = 0.0; // c2
/// assert_eq!(opw_params_flags(&kr6) as u32, OPW_PARAMS_VALID & !OPW_PARAMS_C2);
/// ```
pub fn opw_params_flags<T: Real>(params: &[T; 19]) -> T {
    let mut finite = T::one();
    for &x in params {
        finite *= x.finite_flag();
    }
    let arm = OpwArm::from_flat_unchecked(params);
    let p = &arm.params;
    finite *= p.total_length_flag();
    let (c2_ok, forearm_ok) = p.length_flags((p.a2 * p.a2 + p.c3 * p.c3).sqrt());
    let signs = signs_flag(&arm.signs);
    let bit = |b: u32| T::from_f64(f64::from(b));
    finite * bit(OPW_PARAMS_FINITE)
        + c2_ok * bit(OPW_PARAMS_C2)
        + forearm_ok * bit(OPW_PARAMS_FOREARM)
        + signs * bit(OPW_PARAMS_SIGNS)
}

/// Which parameter of an OPW arm an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpwParameter {
    /// `a1`.
    A1,
    /// `a2`.
    A2,
    /// `b`.
    B,
    /// `c1`.
    C1,
    /// `c2`.
    C2,
    /// `c3`.
    C3,
    /// `c4`.
    C4,
    /// The offset of a joint, 1-based.
    Offset(usize),
    /// The sign correction of a joint, 1-based.
    SignCorrection(usize),
}

impl fmt::Display for OpwParameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OpwParameter::A1 => f.write_str("a1"),
            OpwParameter::A2 => f.write_str("a2"),
            OpwParameter::B => f.write_str("b"),
            OpwParameter::C1 => f.write_str("c1"),
            OpwParameter::C2 => f.write_str("c2"),
            OpwParameter::C3 => f.write_str("c3"),
            OpwParameter::C4 => f.write_str("c4"),
            OpwParameter::Offset(j) => write!(f, "offset of joint {j}"),
            OpwParameter::SignCorrection(j) => write!(f, "sign correction of joint {j}"),
        }
    }
}

/// Why parameters do not make an OPW arm the closed-form inverse applies to.
#[derive(Clone, Debug, PartialEq)]
pub enum OpwError {
    /// A length or an offset is NaN or infinite.
    NotFinite {
        /// Which one.
        parameter: OpwParameter,
    },
    /// `c2` (joint 2 to joint 3) is not positive.
    NonPositiveC2 {
        /// The value given.
        c2: f64,
        /// The smallest accepted (`OPW_LENGTH_TOL` times the sum of the lengths).
        min: f64,
    },
    /// `kappa = |(a2, c3)|`, the distance from joint 3 to the wrist centre, is ~0.
    ZeroForearm {
        /// `a2` given.
        a2: f64,
        /// `c3` given.
        c3: f64,
        /// The smallest accepted kappa.
        min: f64,
    },
    /// The seven lengths' magnitudes sum to more than [`OPW_MAX_LENGTH`].
    TooLong {
        /// The sum of the lengths' magnitudes.
        total: f64,
        /// [`OPW_MAX_LENGTH`].
        max: f64,
    },
    /// A sign correction is neither +1 nor -1.
    BadSignCorrection {
        /// Joint, 1-based.
        joint: usize,
        /// The value given.
        value: i8,
    },
}

impl fmt::Display for OpwError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OpwError::NotFinite { parameter } => write!(f, "OPW parameter {parameter} is not finite"),
            OpwError::NonPositiveC2 { c2, min } => write!(
                f,
                "OPW parameter c2 = {c2} must be positive (at least {min:e}): it is the length from joint 2 to joint 3"
            ),
            OpwError::ZeroForearm { a2, c3, min } => write!(
                f,
                "OPW parameters a2 = {a2}, c3 = {c3}: the distance sqrt(a2^2 + c3^2) from joint 3 to the wrist centre must be positive (at least {min:e})"
            ),
            OpwError::BadSignCorrection { joint, value } => write!(
                f,
                "OPW sign correction of joint {joint} is {value}, must be +1 or -1"
            ),
            OpwError::TooLong { total, max } => write!(
                f,
                "OPW lengths too long: their magnitudes sum to {total:e}, beyond {max:e}, where the inverse's squares of squares of lengths would overflow"
            ),
        }
    }
}

impl core::error::Error for OpwError {}

/// An OPW arm: lengths, joint offsets and sign corrections. Joint values relate to the
/// model angles of the paper by `q = sign * joint - offset`.
///
/// # Geometry and joint convention
///
/// Seven lengths `a1, a2, b, c1, c2, c3, c4` (the paper's Fig. 2). With model angles
/// `q = sign * joint - offset` (per joint), at `q = 0` the arm stands upright:
/// joint 1 is the z axis, joints 2 and 3 are parallel to y through `(a1, 0, c1)` and
/// `(a1, 0, c1 + c2)`, joints 4, 5, 6 are z, y, z through the wrist centre
/// `(a1 + a2, b, c1 + c2 + c3)` and the flange sits `c4` above it with the base
/// orientation. The flange pose is the product of screw exponentials of these lines
/// (as for [`Chain3C`](crate::Chain3C), Eq. 17) times that zero pose, so the target is the same
/// HMD tensor `R + eps0 (rho x) R` (Eq. 5) that [`HyperState`] validates and converts.
///
/// # Branch slots (fixed)
///
/// `slot = 4 * shoulder + 2 * elbow + wrist`, in model angles (before offsets and sign
/// corrections):
///
/// | slot | shoulder | elbow | wrist |
/// |---|---|---|---|
/// | 0 | front | up   | no flip |
/// | 1 | front | up   | flip    |
/// | 2 | front | down | no flip |
/// | 3 | front | down | flip    |
/// | 4 | back  | up   | no flip |
/// | 5 | back  | up   | flip    |
/// | 6 | back  | down | no flip |
/// | 7 | back  | down | flip    |
///
/// - shoulder *front*: the wrist centre is on the `+x` side of joint 1 in the arm's
///   frame (its distance `rho` from the joint-1 axis, less the `b` offset, is measured
///   along the direction of `a1`); *back*: joint 1 turned by about pi, the arm reaching
///   over its own base.
/// - elbow *up*: in the arm's vertical plane, seen with the wrist centre to the right of
///   joint 1, joint 3 is to the left of (counterclockwise from) the directed line
///   joint 2 -> wrist centre; that is above the line wherever the wrist centre is
///   farther from the joint-1 axis than joint 2 is (the usual case). *down*: the other
///   side. (Front up has `q3 + atan2(a2, c3)` in `[0, pi]`, back up in `[-pi, 0]`.)
/// - wrist *no flip*: `q5` in `[0, pi]`; *flip*: `q4 + pi, -q5, q6 + pi`.
///
/// `tests/opw.rs` recomputes the slot of every valid branch from its own angles with
/// these definitions.
///
/// # Output
///
/// Joint `i` is `sign_i * wrap(q_i + offset_i)`, the angle wrapped into (-pi, pi]
/// before the sign correction, higher coefficients `sign_i * q_i[k]`. The dual parts
/// are zero: revolute joints do not translate, and the pose's dual part enters through
/// the flange translation `rho` of `(rho x) = D R^T`. The inverse is evaluated in
/// multidual arithmetic on `R` and `rho` (the paper's formulas with the arc cosines
/// written as `atan2(sqrt(W), A)`, Heron's `W` shared by joints 2 and 3 and each
/// difference of two angles folded into one atan2), Theta(K^2) per operation.
///
/// # Status (bits of [`Status`], computed without branching)
///
/// - `REACHABLE`: the square roots have non-negative arguments on real parts, within
///   [`OPW_REACHABLE_TOL`]: the wrist centre is at least `|b|` from the joint-1 axis,
///   and the triangle joint 2 - joint 3 - wrist centre closes (elbow).
/// - `REGULAR`: away from the shoulder and elbow singularities, in the order-aware sense
///   below, with the arm measure
///   `m_arm = rho / (|a1| + c2 + kappa) sin(elbow) 4 c2 kappa / (c2 + kappa)^2` (at most
///   1 on reachable targets; a NaN stays NaN and fails),
///   `rho` the distance of the wrist centre from the joint-1 axis in the arm plane,
///   `kappa = |(a2, c3)|`, and `sin(elbow)` the sine of the interior angle at joint 3
///   (0 stretched or folded). A product, not a minimum: where both vanish at once (a
///   folded elbow that puts the wrist centre on the joint-1 axis) the errors multiply.
///   The last factor, the balance of the two sides (0.99 or more for the published
///   arms), is small where one is short against the other: joint 2's angle then comes
///   from the short side's direction, its errors grow like `(c2 + kappa)^2 / (c2 kappa)`.
/// - `NONDEGENERATE`: away from the wrist singularity, `m = |sin q5| m_arm` (the wrist
///   angles inherit the arm angles' errors, amplified by `1 / |sin q5|`).
/// - `FINITE`: every output coefficient is finite.
///
/// Order-aware rule: near a singularity the k-th Taylor coefficient of a joint loses
/// accuracy like `eps / m^(k+1)`; a measure `m` passes at order n when
/// `m^(n+1) > OPW_ERROR_GAIN * f64::EPSILON / OPW_ACCURACY`, that is when
/// `m > opw_min_conditioning(n)` (1.1e-5 at order 0, 0.058 at order 3, 0.28 at order 8).
/// The sweep of `tests/opw_sweep.rs` (6000 near-singular cases per order, four arms)
/// measured `err m^(n+1) / eps <= 11` at every order 0-8 (19 on arms with one of c2,
/// kappa 10^-9 to 1 times the other, `lopsided_arms_no_false_accepts`), so
/// `OPW_ERROR_GAIN = 50` leaves a margin of 2.6 or more; it found no valid branch off
/// by more than `OPW_ACCURACY` (relative to `max(1, |value|)`). The constants hold for f64; an
/// `OpwArm<f32>` ([`OpwArm::new_unchecked`], `inverse_raw`) applies the same rule with
/// f32's epsilon against [`VALID_TOL_F32`](crate::VALID_TOL_F32) (1e-3): the threshold
/// is 0.006 at order 0 and 0.28 at order 3 (`tests/opw.rs` measured f32-valid branches
/// within 5e-5 of the f64 inverse). Both hold for
/// targets whose Taylor coefficients are of the order of the arm's size (lengths) and
/// of 1 (angles) in the chosen time unit; a faster motion needs a shorter time unit.
///
/// Error estimate: [`OpwBranch::error_estimate`] is the same rule read as a number, the
/// bound of the least accurate coefficient `OPW_ERROR_GAIN eps / m^(n+1)` with
/// `m = min(m_arm, |sin q5| m_arm)` ([`OpwConditioning::error_estimate`]); a REACHABLE,
/// FINITE branch is valid exactly when it is at most [`OPW_ACCURACY`], so a controller
/// can watch it grow towards the tolerance before the branch is lost.
///
/// # Example
///
/// The KUKA KR6 R700 sixx (metres), joint jets up to jerk, forward then inverse:
///
/// ```
/// use hmd_runtime::{Hmd, OpwArm, OpwParameters};
///
/// let arm = OpwArm::new(
///     OpwParameters { a1: 0.025, a2: -0.035, b: 0.0, c1: 0.400, c2: 0.315, c3: 0.365, c4: 0.080 },
///     [0.0, -core::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
///     [-1, 1, 1, -1, 1, -1],
/// )?;
/// // Joint angles and their Taylor coefficients (rad, rad/s, rad/s^2 / 2, rad/s^3 / 6).
/// let q = [0.3, -0.5, 0.7, 0.2, 0.9, -1.1];
/// let joints: [Hmd<f64, 4>; 6] =
///     q.map(|a| Hmd::from_coefficients([a, 0.2, -0.05, 0.01], [0.0; 4]));
/// let target = arm.forward(&joints); // the flange's hyper-state
/// let solution = arm.inverse(&target);
/// // Slot 0 is front shoulder, elbow up, no wrist flip: the generating configuration.
/// let b = &solution.branches[0];
/// assert!(b.status.is_valid() && b.fk_residual < 1e-12);
/// for (got, want) in b.joints.iter().zip(&joints) {
///     for k in 0..4 {
///         assert!((got.re.c[k] - want.re.c[k]).abs() < 1e-12);
///     }
/// }
/// assert!(solution.valid().count() >= 4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwArm<T> {
    params: OpwParameters<T>,
    offsets: [T; 6],
    signs: [T; 6],
}

/// The raw output of the OPW inverse kernel: 8 branches in the fixed slots of
/// [`OpwArm`], and their status as scalars.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawOpwSolution<T, const K: usize> {
    /// `joints[slot][joint]`: `re` the joint angle's Taylor coefficients, `du` zero
    /// (revolute joints do not translate).
    pub joints: [[Hmd<T, K>; 6]; 8],
    /// Status bits of each branch as a scalar `sum bit_i 2^i` (DESIGN.md table).
    pub status: [T; 8],
}

impl<T: Real, const K: usize> RawOpwSolution<T, K> {
    /// The joint angles in the flat layout of DESIGN.md: 8 branches x 6 joints x K
    /// angle coefficients, slot 0 first (the `du` parts, zero, are not stored).
    pub fn angles_to_flat(&self, out: &mut [T]) -> Result<(), LengthError> {
        LengthError::check("OPW joint angles", 48 * K, out.len())?;
        for (e, j) in self.joints.iter().flatten().enumerate() {
            out[e * K..(e + 1) * K].copy_from_slice(&j.re.c);
        }
        Ok(())
    }
}

impl<const K: usize> RawOpwSolution<f64, K> {
    /// The status words as `u32` bits.
    pub fn status_bits(&self) -> [u32; 8] {
        self.status.map(|s| s as u32)
    }
}

/// Conditioning of one OPW branch at a target, from real parts, both in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwConditioning {
    /// `rho / (|a1| + c2 + kappa) sin(elbow) 4 c2 kappa / (c2 + kappa)^2`: 0 at a
    /// shoulder or elbow singularity, small for an arm with one of c2, kappa short
    /// against the other (the REGULAR measure).
    pub arm: f64,
    /// `|sin q5|`: 0 at the wrist singularity (NONDEGENERATE tests `arm * wrist`).
    pub wrist: f64,
}

impl OpwConditioning {
    /// [`OpwBranch::error_estimate`] of a branch with these measures and `status` at
    /// `order`: [`OpwConditioning::error_estimate`] where the branch is REACHABLE and
    /// FINITE, else infinite.
    pub fn branch_error_estimate(&self, status: Status, order: usize) -> f64 {
        if status.contains(Status::REACHABLE) && status.contains(Status::FINITE) {
            self.error_estimate(order)
        } else {
            f64::INFINITY
        }
    }

    /// The estimated relative error (relative to `max(1, |value|)`) of the least
    /// accurate joint coefficient at order `order`, by the order-aware rule of
    /// [`OpwArm`]: coefficient k of joints 1-3 is within `OPW_ERROR_GAIN eps /
    /// arm^(k+1)`, of joints 4-6 within `OPW_ERROR_GAIN eps / (arm wrist)^(k+1)`, so the
    /// worst is `k = order` with `m = min(arm, arm wrist)` (both measures are at most 1
    /// on reachable targets). Written `OPW_ACCURACY (t / m)^(order + 1)` with
    /// `t = opw_min_conditioning(order)` (`t^(order+1) = OPW_ERROR_GAIN eps /
    /// OPW_ACCURACY` up to rounding), it is at most [`OPW_ACCURACY`] exactly when both
    /// REGULAR (`t < arm`) and NONDEGENERATE (`t < arm wrist`) hold: where a measure
    /// fails, the estimate is above `OPW_ACCURACY` even when `t / m` rounds to 1. Infinite
    /// where a measure is not positive and finite (0, negative, NaN or infinite).
    /// Reachability and finiteness are not looked at here (see
    /// [`OpwBranch::error_estimate`]).
    pub fn error_estimate(&self, order: usize) -> f64 {
        error_estimate_of(self.arm, self.wrist, order)
    }
}

/// [`OpwBranch::error_estimate`] of each slot from a compiled `ik_error` kernel's output
/// (`estimates`, [`OpwArm::error_estimates_raw`]) and the IK's `status`: the estimate
/// where the slot is FINITE, infinite where it is not (the kernel does not compute the
/// joints, so it cannot tell).
pub fn opw_branch_error_estimates(estimates: &[f64; 8], status: &[Status; 8]) -> [f64; 8] {
    core::array::from_fn(|i| {
        if status[i].contains(Status::FINITE) {
            estimates[i]
        } else {
            f64::INFINITY
        }
    })
}

/// One branch of the OPW inverse: joint hyper-states, status and FK residual.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwBranch<const K: usize> {
    /// Joint values base to tip (`re` the angle, `du` zero).
    pub joints: [Hmd<f64, K>; 6],
    /// Which conditions hold (DESIGN.md status bits).
    pub status: Status,
    /// Estimated relative error of the branch's least accurate coefficient,
    /// `max |x - x_exact| / max(1, |x|)` over every joint coefficient, from the
    /// order-aware rule of the status bits ([`OpwConditioning::error_estimate`]): the
    /// branch is valid exactly when it is REACHABLE and FINITE and this is at most
    /// [`OPW_ACCURACY`]. Infinite for an unreachable or non-finite branch (no solution
    /// there to be near), and where a conditioning measure is 0 or NaN. `NaN` from the
    /// `#[hmd_macros::opw]` kernels' `ik`: the compiled kernels do not output the
    /// conditioning (use [`OpwArm::inverse`] for the estimate).
    pub error_estimate: f64,
    /// Largest absolute coefficient difference between the forward kinematics of
    /// `joints` and the target (infinite if either is not finite).
    pub fk_residual: f64,
}

impl<const K: usize> OpwBranch<K> {
    /// `Ok` for a valid branch, else the first condition that fails, with an OPW
    /// message (the [`Status`] bits are those of DESIGN.md; [`Status::check`] words them
    /// for the 3C chain).
    pub fn check(&self) -> Result<(), OpwIkError> {
        for (flag, err) in [
            (Status::REACHABLE, OpwIkError::Unreachable),
            (Status::REGULAR, OpwIkError::Singular),
            (Status::NONDEGENERATE, OpwIkError::Degenerate),
            (Status::FINITE, OpwIkError::NotFinite),
        ] {
            if !self.status.contains(flag) {
                return Err(err);
            }
        }
        Ok(())
    }
}

/// Why a branch of the OPW inverse is not a valid solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpwIkError {
    /// The wrist centre is out of reach for this branch.
    Unreachable,
    /// Too close to a shoulder or elbow singularity for this order (by the conditioning
    /// rule of [`OpwArm::inverse`] or the running bound of [`OpwArm::inverse_tracked`]).
    Singular,
    /// Too close to the wrist singularity (`sin q5 = 0`) for this order (as `Singular`).
    Degenerate,
    /// Some coefficient is not finite.
    NotFinite,
}

impl fmt::Display for OpwIkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            OpwIkError::Unreachable => {
                "target unreachable on this branch: the triangle joint 2 - joint 3 - wrist centre \
                 does not close, or the wrist centre is nearer than |b| to the joint-1 axis"
            }
            OpwIkError::Singular => {
                "too near a shoulder or elbow singularity for this order: the error estimate \
                 exceeds 1e-9 (OpwArm::inverse: the arm's conditioning is below \
                 opw_min_conditioning(order); inverse_tracked: the running error bound)"
            }
            OpwIkError::Degenerate => {
                "too near the wrist singularity (sin q5 = 0) for this order: q4 and q6 are not \
                 accurately determined, the error estimate exceeds 1e-9 (OpwArm::inverse: \
                 |sin q5| times the arm's conditioning is below opw_min_conditioning(order); \
                 inverse_tracked: the running error bound)"
            }
            OpwIkError::NotFinite => "a joint coefficient is not finite",
        })
    }
}

impl core::error::Error for OpwIkError {}

/// All 8 branches of the OPW inverse, in the fixed slots of [`OpwArm`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwSolution<const K: usize> {
    /// `branches[slot]`.
    pub branches: [OpwBranch<K>; 8],
}

impl<const K: usize> OpwSolution<K> {
    /// A placeholder to fill a batch's output buffer before [`OpwArm::inverse_many`]: zero
    /// joints, no status bit set (invalid), infinite error estimate and residual.
    pub fn placeholder() -> Self {
        let b = OpwBranch {
            joints: [Hmd::zero(); 6],
            status: Status(0),
            error_estimate: f64::INFINITY,
            fk_residual: f64::INFINITY,
        };
        OpwSolution { branches: [b; 8] }
    }

    /// The branches with every status bit set.
    pub fn valid(&self) -> impl Iterator<Item = &OpwBranch<K>> {
        self.branches.iter().filter(|b| b.status.is_valid())
    }
}

/// `x` wrapped from (-2 pi, 2 pi] into (-pi, pi], without branching.
fn wrap<T: Real>(x: T) -> T {
    let (pi, tau) = (T::from_f64(PI), T::from_f64(2.0 * PI));
    x + tau * x.le_flag(-pi) - tau * pi.lt_flag(x)
}

/// `x + pi` for `x` in (-pi, pi], wrapped into (-pi, pi].
fn add_pi<T: Real, const K: usize>(mut x: Multidual<T, K>) -> Multidual<T, K> {
    x.c[0] = wrap(x.c[0] + T::from_f64(PI));
    x
}

/// The order-0 part of a target: its coefficients 0 (the measures of the status rule
/// come from them alone).
fn real_parts<T: Real, const K: usize>(target: &DualTensor<T, K>) -> DualTensor<T, 1> {
    DualTensor(core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            let h = &target.0[i][j];
            Hmd::new(Multidual { c: [h.re.c[0]] }, Multidual { c: [h.du.c[0]] })
        })
    }))
}

/// A multidual constant.
fn cst<T: Real, const K: usize>(x: T) -> Multidual<T, K> {
    Multidual::constant(x)
}

/// Everything the inverse computes: joints, status and the conditioning measures.
struct Inverse<T, const K: usize> {
    raw: RawOpwSolution<T, K>,
    arm: [T; 8],
    wrist: [T; 8],
    /// The REACHABLE flag of each slot (0 or 1).
    reachable: [T; 8],
}

impl<T: Real> OpwArm<T> {
    /// An arm from parameters without checks (symbolic tracing, or values already
    /// validated by [`OpwArm::new`]); `signs` must be +1 or -1 and offsets in (-pi, pi].
    /// The inverse still tests c2, kappa and the signs as `new` does, branch-free: where
    /// they fail, no branch is REGULAR or NONDEGENERATE (so none is valid).
    pub fn new_unchecked(params: OpwParameters<T>, offsets: [T; 6], signs: [T; 6]) -> Self {
        OpwArm {
            params,
            offsets,
            signs,
        }
    }

    /// An arm from the flat runtime parameters of a compiled kernel, `[a1, a2, b, c1, c2,
    /// c3, c4, offset[6], sign_correction[6]]`, without checks, as
    /// [`OpwArm::new_unchecked`] ([`opw_params_flags`] says what is wrong with them).
    pub fn from_flat_unchecked(v: &[T; 19]) -> Self {
        let params = OpwParameters {
            a1: v[0],
            a2: v[1],
            b: v[2],
            c1: v[3],
            c2: v[4],
            c3: v[5],
            c4: v[6],
        };
        let offsets = core::array::from_fn(|j| v[7 + j]);
        let signs = core::array::from_fn(|j| v[13 + j]);
        OpwArm::new_unchecked(params, offsets, signs)
    }

    /// The seven lengths.
    pub fn parameters(&self) -> &OpwParameters<T> {
        &self.params
    }

    /// The joint offsets (`q = sign * joint - offset`).
    pub fn offsets(&self) -> &[T; 6] {
        &self.offsets
    }

    /// The sign corrections, +1 or -1.
    pub fn sign_corrections(&self) -> &[T; 6] {
        &self.signs
    }

    /// The six joint lines at the zero configuration (model angles 0), base to tip.
    pub fn joint_lines(&self) -> [Line<T>; 6] {
        let p = &self.params;
        let o = T::zero();
        let (z, y) = ([o, o, T::one()], [o, T::one(), o]);
        // moment = point x direction.
        let m = |pt: [T; 3], u: [T; 3]| {
            [
                pt[1] * u[2] - pt[2] * u[1],
                pt[2] * u[0] - pt[0] * u[2],
                pt[0] * u[1] - pt[1] * u[0],
            ]
        };
        let j2 = [p.a1, o, p.c1];
        let j3 = [p.a1, o, p.c1 + p.c2];
        let wc = [p.a1 + p.a2, p.b, p.c1 + p.c2 + p.c3];
        [
            Line::new_unchecked(z, [o; 3]),
            Line::new_unchecked(y, m(j2, y)),
            Line::new_unchecked(y, m(j3, y)),
            Line::new_unchecked(z, m(wc, z)),
            Line::new_unchecked(y, m(wc, y)),
            Line::new_unchecked(z, m(wc, z)),
        ]
    }

    /// Model angles `q = sign * joint - offset` of a joint hyper-state.
    fn model_angle<const K: usize>(&self, i: usize, joint: &Hmd<T, K>) -> Hmd<T, K> {
        let mut q = joint.scale(self.signs[i]);
        q.re.c[0] -= self.offsets[i];
        q
    }

    /// Forward kinematics on the hyper-state: the flange's HMD tensor for six joint
    /// hyper-states (base to tip; `re` the angle, `du` a translation along the joint
    /// line, zero for revolute joints): `exp(q1 L1) ... exp(q6 L6) G0` (Eq. 17) with the
    /// lines of [`OpwArm::joint_lines`] and `G0` the flange pose at `q = 0`.
    pub fn forward_tensor<const K: usize>(&self, joints: &[Hmd<T, K>; 6]) -> DualTensor<T, K> {
        let lines = self.joint_lines();
        let mut t = lines[0].screw(&self.model_angle(0, &joints[0]));
        for i in 1..6 {
            t = t.mul_tensor(&lines[i].screw(&self.model_angle(i, &joints[i])));
        }
        // Times G0 = (I + eps0 (p0 x)) I, a dual constant: entry (k, j) of (p0 x).
        let p = &self.params;
        let p0 = [p.a1 + p.a2, p.b, p.c1 + p.c2 + p.c3 + p.c4];
        let o = T::zero();
        let s = [[o, -p0[2], p0[1]], [p0[2], o, -p0[0]], [-p0[1], p0[0], o]];
        DualTensor([0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let mut e = t.0[i][j];
                for (k, sk) in s.iter().enumerate() {
                    e.du += t.0[i][k].re.scale(sk[j]);
                }
                e
            })
        }))
    }

    /// The closed-form inverse (Brandstötter et al. 2014, Sec. 3), branch-free: all 8
    /// branches in the fixed slots of [`OpwArm`], with status words.
    pub fn inverse_raw<const K: usize>(&self, target: &DualTensor<T, K>) -> RawOpwSolution<T, K> {
        self.solve(target).raw
    }

    /// The error estimates of the 8 branches at `target`, branch-free (the compiled
    /// `ik_error` kernels trace it): [`OpwConditioning::error_estimate`] at order `K - 1`
    /// of each slot's measures, from an order-0 solve on the target's real parts (so
    /// cheap at any order), for `T::epsilon()`; infinite where the slot is not REACHABLE
    /// or the target's coefficients are not all finite (NaN, infinite, or so large that
    /// their sum overflows).
    ///
    /// This is [`OpwBranch::error_estimate`] wherever the branch is FINITE in the status
    /// of [`OpwArm::inverse_raw`] and the target's coefficients have a finite sum. A
    /// branch that is not FINITE (joints that overflow from a finite target) is not
    /// valid whatever this says, and [`OpwArm::inverse`] gives it an infinite estimate.
    pub fn error_estimates_raw<const K: usize>(&self, target: &DualTensor<T, K>) -> [T; 8] {
        let real = real_parts(target);
        // Every target coefficient finite (as FINITE tests the joints: a sum that is not
        // finite, which a NaN, an infinity or an overflow makes).
        let finite = target.coefficient_sum().finite_flag();
        let s = self.solve(&real);
        core::array::from_fn(|i| {
            let e = error_estimate_of(s.arm[i], s.wrist[i], K - 1);
            e.max(infinite_unless(s.reachable[i] * finite))
        })
    }

    /// [`OpwArm::inverse_tracked`] on any dual tensor (not checked as a hyper-state),
    /// branch-free (the compiled `ik_tracked` kernels trace it): the 8 slots' joints and
    /// status words, and each slot's error estimate (the running bound, as
    /// `inverse_tracked`'s `error_estimate`).
    pub fn inverse_tracked_raw<const K: usize>(
        &self,
        target: &DualTensor<T, K>,
    ) -> (RawOpwSolution<T, K>, [T; 8]) {
        let x = Tracked::exact;
        let tracked =
            OpwArm::new_unchecked(self.params.map(x), self.offsets.map(x), self.signs.map(x));
        let t = DualTensor(
            target
                .0
                .map(|row| row.map(|h| Hmd::from_coefficients(h.re.c.map(x), h.du.c.map(x)))),
        );
        // The measures need only be above rounding: the running bound decides accuracy.
        let s = tracked.solve_with(&t, T::epsilon());
        let infinity = T::from_f64(f64::INFINITY);
        let accuracy = T::from_f64(accuracy(T::epsilon()));
        let valid_word = T::from_f64(f64::from(Status::VALID.0));
        let (regular, nondegenerate) = (
            T::from_f64(f64::from(Status::REGULAR.0)),
            T::from_f64(f64::from(Status::NONDEGENERATE.0)),
        );
        let mut bounds = [infinity; 8];
        let mut status = [T::zero(); 8];
        for i in 0..8 {
            let bits = s.raw.status[i].value;
            let mut bound = T::zero();
            for c in s.raw.joints[i].iter().flat_map(|j| j.re.c) {
                let r = c.relative_bound();
                // A bound that is NaN (0 / 0 at a singular operand) or infinite counts as
                // infinite.
                bound = bound.max(r.finite_flag().select(r, infinity));
            }
            // Only the four bits exist, so a valid word is the largest one.
            let valid = valid_word.le_flag(bits);
            let inaccurate = accuracy.lt_flag(bound);
            // Inaccurate: the bit of the nearer singularity goes (a NaN measure: REGULAR).
            let lost = s.wrist[i]
                .value
                .lt_flag(s.arm[i].value)
                .select(nondegenerate, regular);
            status[i] = bits - valid * inaccurate * lost;
            // Not valid already: its bits stay those of the measures, its bound infinite.
            bounds[i] = valid.select(bound, infinity);
        }
        let joints = s.raw.joints.map(|slot| {
            slot.map(|j| Hmd::from_coefficients(j.re.c.map(|c| c.value), j.du.c.map(|c| c.value)))
        });
        (RawOpwSolution { joints, status }, bounds)
    }

    fn solve<const K: usize>(&self, target: &DualTensor<T, K>) -> Inverse<T, K> {
        let order = Multidual::<T, K>::ORDER;
        self.solve_with(target, min_conditioning(order, T::epsilon()))
    }

    /// [`OpwArm::solve`] with `min_measure` the smallest accepted conditioning measure of
    /// REGULAR and NONDEGENERATE: the order-aware [`min_conditioning`] for the status rule,
    /// or only above rounding for [`OpwArm::inverse_tracked`], which decides accuracy by
    /// its running error bound.
    fn solve_with<const K: usize>(
        &self,
        target: &DualTensor<T, K>,
        min_measure: f64,
    ) -> Inverse<T, K> {
        let p = self.params;
        let zero = T::zero();
        let two = T::from_f64(2.0);
        let (r, pos) = target.rotation_translation();
        // Wrist centre c = p - c4 R z.
        let cx = pos[0] - r[0][2].scale(p.c4);
        let cy = pos[1] - r[1][2].scale(p.c4);
        let cz = pos[2] - r[2][2].scale(p.c4);

        // Shoulder: rho = sqrt(cx^2 + cy^2 - b^2), the wrist centre's distance from
        // the joint-1 axis in the arm plane. In the frame turned by q1 the wrist centre
        // is at (rho, b) (front) or (-rho, b) (back).
        let mut r2 = cx * cx + cy * cy;
        r2.c[0] -= p.b * p.b;
        let r2_0 = r2.c[0];
        r2.c[0] = r2_0.max(zero);
        let rho = r2.sqrt();
        let q1_front = (cy * rho - cx.scale(p.b)).atan2(&(cx * rho + cy.scale(p.b)));
        let q1_back = (-(cy * rho) - cx.scale(p.b)).atan2(&(cy.scale(p.b) - cx * rho));

        // Arm plane: the wrist centre relative to joint 2 is (u, v), u horizontal along
        // the arm, v vertical. The triangle joint 2 - joint 3 - wrist centre has sides
        // s = |(u, v)|, c2, kappa; with B = s^2 - c2^2 - kappa^2 and A = B + 2 c2^2,
        // W = 4 c2^2 kappa^2 - B^2 = (4 area)^2 serves both angles:
        //   angle at joint 2 = atan2(sqrt W, A), elbow = atan2(sqrt W, B)
        // (the paper's arc cosines, without dividing by s).
        let kappa2 = p.a2 * p.a2 + p.c3 * p.c3;
        let kappa = kappa2.sqrt();
        let c2sq = p.c2 * p.c2;
        let reach = p.a1.abs() + p.c2 + kappa;
        let v = cz - cst(p.c1);
        let triangle = |u: Multidual<T, K>| {
            let mut b = u * u + v * v;
            b.c[0] -= c2sq + kappa2;
            let mut a = b;
            a.c[0] += two * c2sq;
            let mut w2 = (b * b).scale(-T::one());
            w2.c[0] += T::from_f64(4.0) * c2sq * kappa2;
            let w2_0 = w2.c[0];
            w2.c[0] = w2_0.max(zero);
            (a, b, w2.sqrt(), w2_0)
        };
        // q3 + psi3 = +-elbow, psi3 = atan2(a2, c3), as one atan2 each.
        let q3_of = |w: &Multidual<T, K>, b: &Multidual<T, K>, sign: T| {
            let ws = w.scale(sign);
            (ws.scale(p.c3) - b.scale(p.a2)).atan2(&(b.scale(p.c3) + ws.scale(p.a2)))
        };
        let mut uf = rho;
        uf.c[0] -= p.a1;
        let mut ub = rho;
        ub.c[0] += p.a1;
        let (af, bf, wf, wf2_0) = triangle(uf);
        let (ab, bb, wb, wb2_0) = triangle(ub);
        let (one, m_one) = (T::one(), -T::one());
        // (q1, q2, q3) of the four arm branches: front up, front down, back up, back down.
        let arms = [
            (
                q1_front,
                (uf * af - v * wf).atan2(&(v * af + uf * wf)),
                q3_of(&wf, &bf, one),
            ),
            (
                q1_front,
                (uf * af + v * wf).atan2(&(v * af - uf * wf)),
                q3_of(&wf, &bf, m_one),
            ),
            (
                q1_back,
                (wb * v - ab * ub).atan2(&(ab * v + wb * ub)),
                q3_of(&wb, &bb, m_one),
            ),
            (
                q1_back,
                (-(ub * ab + v * wb)).atan2(&(v * ab - ub * wb)),
                q3_of(&wb, &bb, one),
            ),
        ];

        // Status measures of the arm (real parts).
        let thr = T::from_f64(min_measure);
        let rtol = T::from_f64(OPW_REACHABLE_TOL);
        let elbow_scale = two * p.c2 * kappa;
        // sqrt(W) / (2 c2 kappa) = sin(elbow), times the sides' balance
        // 4 c2 kappa / (c2 + kappa)^2: with one side short against the other, joint 2's
        // angle comes from the short side's direction, and B's rounding (eps (c2 +
        // kappa)^2) over W's scale grows its errors by (c2 + kappa)^2 / (4 c2 kappa) at
        // every order. So sqrt(W) * 2 / (c2 + kappa)^2; 1 for a balanced arm (0.99 or
        // more for the published ones).
        let sides = p.c2 + kappa;
        let elbow_measure_scale = sides * sides / two;
        // All factors are <= 1 on reachable targets (triangle inequality, B^2 >= 0,
        // AM-GM); no clamp, so that a NaN propagates into the flags (lt_flag(thr, NaN)
        // = 0).
        let shoulder_m = rho.c[0] / reach;
        let reach_ok = (-r2_0).le_flag(rtol * reach * reach);
        let arm_measure = |w: &Multidual<T, K>| shoulder_m * (w.c[0] / elbow_measure_scale);
        let arm_reach = |w2_0: T| reach_ok * (-w2_0).le_flag(rtol * elbow_scale * elbow_scale);
        let shared = [
            (arm_measure(&wf), arm_reach(wf2_0)),
            (arm_measure(&wb), arm_reach(wb2_0)),
        ];
        // The parameters `OpwArm::new` checks, as a flag (runtime parameters, or an arm
        // built unchecked): c2 and kappa above OPW_LENGTH_TOL of the lengths' sum, signs
        // exactly +-1 (`opw_params_flags` less finiteness). Where they fail no branch is REGULAR or NONDEGENERATE. 1 for an arm
        // from `OpwArm::new`, and folded away in kernels with constant parameters.
        let (c2_ok, forearm_ok) = p.length_flags(kappa);
        let params_ok = c2_ok * forearm_ok * signs_flag(&self.signs);

        let mut joints = [[Hmd::zero(); 6]; 8];
        let mut status = [zero; 8];
        let mut arm_m = [zero; 8];
        let mut wrist_m = [zero; 8];
        let mut reachable_m = [zero; 8];
        for (i, (q1, q2, q3)) in arms.iter().enumerate() {
            // Wrist: R_w = (Rz(q1) Ry(q2 + q3))^T R = Rz(q4) Ry(q5) Rz(q6).
            let (s1, c1) = q1.sin_cos();
            let (s23, c23) = (*q2 + *q3).sin_cos();
            let h2 = c1 * r[0][2] + s1 * r[1][2];
            let x4 = c23 * h2 - s23 * r[2][2]; // s5 c4
            let y4 = c1 * r[1][2] - s1 * r[0][2]; // s5 s4
            let m5 = s23 * h2 + c23 * r[2][2]; // c5
            let h0 = c1 * r[0][0] + s1 * r[1][0];
            let h1 = c1 * r[0][1] + s1 * r[1][1];
            let x6 = -(s23 * h0 + c23 * r[2][0]); // s5 c6
            let y6 = s23 * h1 + c23 * r[2][1]; // s5 s6
            let n4 = x4 * x4 + y4 * y4;
            let q4 = y4.atan2_with_norm(&x4, &n4);
            let s5 = n4.sqrt();
            let q5 = s5.atan2(&m5);
            let q6 = y6.atan2(&x6);
            let wrist_measure = s5.c[0];
            let (arm_measure, reachable) = shared[i / 2];
            let regular = thr.lt_flag(arm_measure) * params_ok;
            let nondegenerate = thr.lt_flag(wrist_measure * arm_measure) * params_ok;
            let bits = reachable
                + regular * T::from_f64(Status::REGULAR.0 as f64)
                + nondegenerate * T::from_f64(Status::NONDEGENERATE.0 as f64);
            for (flip, model) in [
                [*q1, *q2, *q3, q4, q5, q6],
                [*q1, *q2, *q3, add_pi(q4), -q5, add_pi(q6)],
            ]
            .into_iter()
            .enumerate()
            {
                let slot = 2 * i + flip;
                let mut sum = zero;
                for (j, q) in model.iter().enumerate() {
                    // joint = sign * (q + offset), the angle wrapped into (-pi, pi].
                    let mut a = *q;
                    a.c[0] = wrap(a.c[0] + self.offsets[j]);
                    let a = a.scale(self.signs[j]);
                    for k in 0..K {
                        sum += a.c[k];
                    }
                    joints[slot][j] = Hmd::new(a, Multidual::zero());
                }
                status[slot] = bits + sum.finite_flag() * T::from_f64(Status::FINITE.0 as f64);
                arm_m[slot] = arm_measure;
                wrist_m[slot] = wrist_measure;
                reachable_m[slot] = reachable;
            }
        }
        Inverse {
            raw: RawOpwSolution { joints, status },
            arm: arm_m,
            wrist: wrist_m,
            reachable: reachable_m,
        }
    }
}

impl OpwArm<f64> {
    /// An OPW arm, checked: every value finite, `c2 > 0` and `sqrt(a2^2 + c3^2) > 0`
    /// (relative to the sum of the lengths, [`OPW_LENGTH_TOL`]), sign corrections +1 or
    /// -1. Offsets are wrapped into (-pi, pi].
    pub fn new(
        params: OpwParameters<f64>,
        offsets: [f64; 6],
        sign_corrections: [i8; 6],
    ) -> Result<Self, OpwError> {
        let p = params;
        let named = [
            (OpwParameter::A1, p.a1),
            (OpwParameter::A2, p.a2),
            (OpwParameter::B, p.b),
            (OpwParameter::C1, p.c1),
            (OpwParameter::C2, p.c2),
            (OpwParameter::C3, p.c3),
            (OpwParameter::C4, p.c4),
        ];
        for (parameter, x) in named {
            if !x.is_finite() {
                return Err(OpwError::NotFinite { parameter });
            }
        }
        for (j, o) in offsets.iter().enumerate() {
            if !o.is_finite() {
                return Err(OpwError::NotFinite {
                    parameter: OpwParameter::Offset(j + 1),
                });
            }
        }
        for (j, &s) in sign_corrections.iter().enumerate() {
            if s != 1 && s != -1 {
                return Err(OpwError::BadSignCorrection {
                    joint: j + 1,
                    value: s,
                });
            }
        }
        // Every value is finite here, so the comparisons below are total.
        if p.total_length_flag() == 0.0 {
            return Err(OpwError::TooLong {
                total: p.total_length(),
                max: OPW_MAX_LENGTH,
            });
        }
        let min = p.min_length();
        if p.c2 <= min {
            return Err(OpwError::NonPositiveC2 { c2: p.c2, min });
        }
        if f64_fns::hypot(p.a2, p.c3) <= min {
            return Err(OpwError::ZeroForearm {
                a2: p.a2,
                c3: p.c3,
                min,
            });
        }
        let offsets = offsets.map(|o| {
            // In range: kept exactly (wrapping -0.1 would move it by an ulp of 2 pi).
            if o > -PI && o <= PI {
                return o;
            }
            let w = f64_fns::rem_euclid(o, 2.0 * PI);
            if w > PI {
                w - 2.0 * PI
            } else {
                w
            }
        });
        Ok(OpwArm {
            params,
            offsets,
            signs: sign_corrections.map(f64::from),
        })
    }

    /// Forward kinematics on the hyper-state.
    pub fn forward<const K: usize>(&self, joints: &[Hmd<f64, K>; 6]) -> HyperState<K> {
        HyperState::from_tensor_unchecked(self.forward_tensor(joints))
    }

    /// The raw inverse kernel over `f64`: all 8 branches and the status words.
    pub fn inverse_kernel<const K: usize>(
        &self,
        target: &DualTensor<f64, K>,
    ) -> ([[Hmd<f64, K>; 6]; 8], [u32; 8]) {
        let raw = self.inverse_raw(target);
        (raw.joints, raw.status_bits())
    }

    /// The conditioning measures of each branch slot at `target` (the `m` of the
    /// REGULAR and NONDEGENERATE rules; compare with [`opw_min_conditioning`]).
    pub fn conditioning<const K: usize>(&self, target: &HyperState<K>) -> [OpwConditioning; 8] {
        let s = self.solve(target.tensor());
        core::array::from_fn(|i| OpwConditioning {
            arm: s.arm[i],
            wrist: s.wrist[i],
        })
    }

    /// The error estimates of the 8 branches of `target` given their `status` words (from
    /// a compiled kernel, say): the conditioning measures from the target's real parts
    /// (an order-0 solve, so cheap at any order; the same measures as
    /// [`OpwArm::inverse`]'s) and [`OpwConditioning::branch_error_estimate`] at order
    /// `K - 1`.
    pub fn error_estimates<const K: usize>(
        &self,
        target: &DualTensor<f64, K>,
        status: &[Status; 8],
    ) -> [f64; 8] {
        let real = real_parts(target);
        let s = self.solve(&real);
        core::array::from_fn(|i| {
            OpwConditioning {
                arm: s.arm[i],
                wrist: s.wrist[i],
            }
            .branch_error_estimate(status[i], K - 1)
        })
    }

    /// The closed-form inverse on a validated hyper-state: all 8 branches with status,
    /// error estimate ([`OpwBranch::error_estimate`]) and forward-kinematics residual.
    pub fn inverse<const K: usize>(&self, target: &HyperState<K>) -> OpwSolution<K> {
        let s = self.solve(target.tensor());
        let status = s.raw.status_bits();
        OpwSolution {
            branches: core::array::from_fn(|i| {
                let joints = s.raw.joints[i];
                let status = Status(status[i]);
                let conditioning = OpwConditioning {
                    arm: s.arm[i],
                    wrist: s.wrist[i],
                };
                OpwBranch {
                    joints,
                    status,
                    error_estimate: conditioning.branch_error_estimate(status, K - 1),
                    fk_residual: residual(&self.forward_tensor(&joints), target.tensor()),
                }
            }),
        }
    }

    /// The closed-form inverse with a running error analysis: the same computation as
    /// [`OpwArm::inverse`] over [`Tracked`] scalars, so that every joint coefficient
    /// carries a first-order bound on its rounding error, and the status decided on those
    /// bounds instead of the conditioning measures' order-aware rule (as
    /// [`Chain3C::inverse_tracked`](crate::Chain3C::inverse_tracked) does for the 3C chain).
    ///
    /// `joints` are bit-equal to `inverse`'s. `error_estimate` is the largest `bound /
    /// max(1, |x|)` over the branch's coefficients (infinite where a bound is NaN or
    /// infinite, and for a branch that is not REACHABLE or not FINITE, or whose measure is
    /// within rounding of a singularity, `arm` or `arm wrist` at most `eps`). A branch
    /// is valid when it is REACHABLE and FINITE and that bound is at most
    /// [`OPW_ACCURACY`]; where the bound exceeds it, the branch loses NONDEGENERATE when
    /// its wrist measure is the smaller of the two measures (`wrist < arm`: the wrist
    /// singularity is the nearer), else REGULAR. The bound follows the actual values, so
    /// it accepts many accurate branches near a singularity that the conditioning rule,
    /// a worst case over all targets with the same measures, rejects; at about 4 times
    /// the work.
    pub fn inverse_tracked<const K: usize>(&self, target: &HyperState<K>) -> OpwSolution<K> {
        let (raw, bounds) = self.inverse_tracked_raw(target.tensor());
        let status = raw.status_bits();
        OpwSolution {
            branches: core::array::from_fn(|i| OpwBranch {
                joints: raw.joints[i],
                status: Status(status[i]),
                error_estimate: bounds[i],
                fk_residual: residual(&self.forward_tensor(&raw.joints[i]), target.tensor()),
            }),
        }
    }

    /// [`OpwArm::inverse`] of every target: `out[i] = self.inverse(&targets[i])` (the
    /// same code, so the same results), lengths checked first; nothing allocated.
    pub fn inverse_many<const K: usize>(
        &self,
        targets: &[HyperState<K>],
        out: &mut [OpwSolution<K>],
    ) -> Result<(), BatchLengthError> {
        BatchLengthError::check("out", out.len(), "targets", targets.len())?;
        for (t, o) in targets.iter().zip(out.iter_mut()) {
            *o = self.inverse(t);
        }
        Ok(())
    }

    /// [`OpwArm::inverse_many`] on `threads` scoped threads (0: the available
    /// parallelism), one contiguous chunk each; spawning allocates the threads' stacks.
    #[cfg(feature = "std")]
    pub fn inverse_many_par<const K: usize>(
        &self,
        threads: usize,
        targets: &[HyperState<K>],
        out: &mut [OpwSolution<K>],
    ) -> Result<(), BatchLengthError> {
        BatchLengthError::check("out", out.len(), "targets", targets.len())?;
        par_chunks(threads, targets, out, |t, o| self.inverse_many(t, o))
    }

    /// [`OpwArm::inverse_many_par`] with [`OpwArm::inverse_tracked`]: `out[i] =
    /// self.inverse_tracked(&targets[i])`.
    #[cfg(feature = "std")]
    pub fn inverse_tracked_many_par<const K: usize>(
        &self,
        threads: usize,
        targets: &[HyperState<K>],
        out: &mut [OpwSolution<K>],
    ) -> Result<(), BatchLengthError> {
        par_map(threads, targets, out, |t| self.inverse_tracked(t))
    }
}
