//! 3C serial chains: forward kinematics (Eq. 17) and the closed-form inverse on the
//! hyper-state (Algorithm 1, Eq. 23-37).

use crate::axes::{AxisMeasures, AXIS_PARALLEL_TOL};
use crate::{
    BatchLengthError, DualTensor, DualVector, Hmd, HyperState, Line, Multidual, Real, Status,
    Tracked,
};
use core::fmt;

/// REACHABLE is set when `c^2 <= (a^2 + b^2) (1 + REACHABLE_TOL)` on real parts (Eq. 21).
pub const REACHABLE_TOL: f64 = 1e-12;
/// REGULAR is set when `d^2 > REGULAR_TOL (a^2 + b^2)` on real parts (Eq. 29).
pub const REGULAR_TOL: f64 = 1e-12;
/// NONDEGENERATE is set when `|u1 x R u3|^2 > NONDEGENERATE_TOL` on real parts (Eq. 22).
pub const NONDEGENERATE_TOL: f64 = 1e-12;

/// A branch is valid only if every output coefficient is estimated to be within
/// `VALID_TOL * max(1, |x|)` of the exact solution for the given target.
pub const VALID_TOL: f64 = 1e-9;
/// [`VALID_TOL`] of a computation in single precision (`f32`, or a kernel traced for
/// `float`): every coefficient within `1e-3 * max(1, |x|)` of the exact solution. The
/// error bound of a perfectly conditioned target is already
/// `ERROR_GAIN_TRANSLATION * f32::EPSILON = 7e-5`, so a tighter tolerance would reject
/// nearly every target; 1e-3 leaves a factor 14 for conditioning at order 0 (README.md,
/// "Single precision", has the measured errors and valid fractions per order).
pub const VALID_TOL_F32: f64 = 1e-3;

/// The validity tolerance of a computation whose machine epsilon is `eps`
/// ([`Real::epsilon`]): [`VALID_TOL`] for double precision, [`VALID_TOL_F32`] for any
/// coarser format.
pub fn valid_tol(eps: f64) -> f64 {
    if eps <= f64::EPSILON {
        VALID_TOL
    } else {
        VALID_TOL_F32
    }
}
/// Gain of the angle-coefficient error bound of [`Chain3C::inverse_raw`], fitted to a
/// double-double sweep (3 times the largest error / bound ratio seen, 15.8). In the 10^5
/// sweep of scripts/status_sweep no accepted branch is off by more than [`VALID_TOL`].
pub const ERROR_GAIN_ANGLE: f64 = 48.0;
/// Gain of the translation-coefficient error bound (3 times the largest ratio seen, 196).
pub const ERROR_GAIN_TRANSLATION: f64 = 600.0;
/// Extra factor of both gains at orders 8 to 10: when the 10^5 sweep judged more targets
/// (its reference's accuracy also read from the running bound), an order-10 branch was
/// off by 1.68 times the bound with the gains above (orders 9 and 8: up to 0.96 and 0.44
/// times), so the factor restores the 3x margin there; lower orders keep their fit.
pub const ERROR_GAIN_HIGH_ORDER: f64 = 5.0;
/// Below this sine of the angle between consecutive axes (`|u1 x u2|` or `|u2 x u3|`)
/// the error bound of [`Chain3C::inverse_raw`] grows by `(ERROR_PARALLEL_SINE / s)^2.5`:
/// nearly parallel axes lose about `eps / s^2` at every order (against a double-double
/// reference: 1e-8 at s = 0.01, 2e-6 at s = 0.001, 4e-4 at s = 1e-4), which the gains
/// above, fitted on axes at least 0.2 apart, do not see. Checked by the near-parallel
/// kind of tests/status_sweep.rs (sines down to 1e-5): 0.05 had false accepts there, 0.1
/// none but branches off by up to 6 times their bound; 0.2 is where the fit's axes begin.
pub const ERROR_PARALLEL_SINE: f64 = 0.2;
/// Lengths up to this (the lines' distances from the origin, the target's translation) are
/// inside the fit of [`ERROR_GAIN_TRANSLATION`] (its chains' lines pass within about 3
/// units of the origin); beyond it the translation bound grows with the length, as
/// rounding in the dual parts does (order 0, lines 1e6 from the origin: errors 1.2e-7).
pub const ERROR_LENGTH_SCALE: f64 = 3.0;

/// A spatial chain of three cylindrical (screw) joints given by constant lines in the
/// base frame at the zero configuration; the kinematic map is the product of screw
/// exponentials `exp(alpha1 u1 x) exp(alpha2 u2 x) exp(alpha3 u3 x)` (Eq. 17).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chain3C<T> {
    lines: [Line<T>; 3],
}

/// Why three lines do not make a chain the closed-form IK applies to.
#[derive(Clone, Debug, PartialEq)]
pub enum ChainError {
    /// Two consecutive axes are parallel: `|Re(u_a x u_b)|` is below the tolerance.
    ParallelAxes {
        /// First joint, 1-based.
        first: usize,
        /// Second joint, 1-based.
        second: usize,
        /// `|Re(u_first x u_second)|`, the sine of the angle between the directions.
        sine: f64,
    },
    /// A line is not a unit dual vector (possible only for lines built unchecked).
    NotUnitLine {
        /// Joint, 1-based.
        joint: usize,
        /// `| |u| - 1 |` or `|u . m|`, whichever is larger.
        error: f64,
    },
}

impl fmt::Display for ChainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ChainError::ParallelAxes {
                first,
                second,
                sine,
            } => write!(
                f,
                "joint {second} is parallel to joint {first}: |u{second} x u{first}| = {sine:e} \
                 (the Main Theorem needs Re(u2 x u1) != 0 and Re(u2 x u3) != 0, \
                 tolerance {AXIS_PARALLEL_TOL:e})"
            ),
            ChainError::NotUnitLine { joint, error } => {
                write!(f, "joint {joint} is not a unit line (error {error:e})")
            }
        }
    }
}

impl core::error::Error for ChainError {}

/// The raw output of the inverse kernel: both branches and their status as scalars.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawSolution<T, const K: usize> {
    /// `joints[branch][joint]`, branch 0 the paper's primary solution.
    pub joints: [[Hmd<T, K>; 3]; 2],
    /// Status bits of each branch as a scalar `sum bit_i 2^i` (DESIGN.md table).
    pub status: [T; 2],
    /// Estimated relative error of each branch's least accurate coefficient:
    /// `max |x - x_exact| / max(1, |x|)` over every output coefficient (see
    /// [`Chain3C::inverse_raw`]); infinite or NaN where the branch is singular.
    pub error: [T; 2],
}

impl<const K: usize> RawSolution<f64, K> {
    /// The status words as `u32` bits.
    pub fn status_bits(&self) -> [u32; 2] {
        self.status.map(|s| s as u32)
    }
}

/// Conditioning of a target for a chain (see [`Chain3C::conditioning`]), both in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conditioning {
    /// `d / sqrt(a^2 + b^2)` (Eq. 25-29): 0 at a singular target (the branches coincide),
    /// 1 where `c = 0`.
    pub regular: f64,
    /// `|u1 x R u3|` (22): 0 at a degenerate target, 1 where `R u3` is orthogonal to `u1`.
    pub nondegenerate: f64,
}

impl Conditioning {
    /// The smaller of the two.
    pub fn min(&self) -> f64 {
        self.regular.min(self.nondegenerate)
    }
}

/// One branch of the inverse: joint hyper-states, status and forward-kinematics residual.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch<const K: usize> {
    /// Joint values base to tip: `re` the angle alpha(t), `du` the translation d(t).
    pub joints: [Hmd<f64, K>; 3],
    /// Which conditions hold (DESIGN.md status bits; REGULAR and NONDEGENERATE are
    /// order-aware: a valid branch is accurate to [`VALID_TOL`]).
    pub status: Status,
    /// Estimated relative error of the least accurate coefficient (`RawSolution::error`),
    /// `max |x - x_exact| / max(1, |x|)`; infinite or NaN where the branch is singular.
    pub error_estimate: f64,
    /// Largest absolute difference, over all coefficients, between the forward kinematics
    /// of `joints` and the target (infinite if either is not finite).
    pub fk_residual: f64,
}

/// Both branches of the closed-form inverse, in DESIGN.md's order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution<const K: usize> {
    /// `branches[0]`: `alpha2 = atan2(b c + a d, a c - b d)`, the paper's primary solution.
    pub branches: [Branch<K>; 2],
}

impl<const K: usize> Solution<K> {
    /// The branches with every status bit set.
    pub fn valid(&self) -> impl Iterator<Item = &Branch<K>> {
        self.branches.iter().filter(|b| b.status.is_valid())
    }
}

fn lift<T: Real, const K: usize>(x: Hmd<T, 1>) -> Hmd<T, K> {
    Hmd::from_dual(x.re.c[0], x.du.c[0])
}

impl<T: Real> Chain3C<T> {
    /// A chain from three lines without checking the axis conditions (symbolic tracing,
    /// or lines already validated). The inverse still tests them, branch-free: where they
    /// fail, no branch is REGULAR or NONDEGENERATE (so none is valid).
    pub fn new_unchecked(lines: [Line<T>; 3]) -> Self {
        Chain3C { lines }
    }

    /// The joint lines, base to tip.
    pub fn lines(&self) -> &[Line<T>; 3] {
        &self.lines
    }

    /// Forward kinematics on the hyper-state (Eq. 17, 19): the HMD tensor of the tip for
    /// joint hyper-states `joints` (base to tip).
    pub fn forward_tensor<const K: usize>(&self, joints: &[Hmd<T, K>; 3]) -> DualTensor<T, K> {
        let e1 = self.lines[0].screw(&joints[0]);
        let e2 = self.lines[1].screw(&joints[1]);
        let e3 = self.lines[2].screw(&joints[2]);
        e1.mul_tensor(&e2).mul_tensor(&e3)
    }

    /// The closed-form inverse (Algorithm 1), branch-free: both branches are always
    /// computed and the status bits are arithmetic results.
    ///
    /// Error estimate (`RawSolution::error`), fitted to and checked against a
    /// double-double reference (tests/status_sweep.rs): with `m1 = d / sqrt(a^2 + b^2)`,
    /// `g = |u1 x R u3|` on real parts (see [`Chain3C::conditioning`]) and the target's
    /// growth of the target's coefficients `P_0 = 1`,
    /// `P_k = max(P_(k-1), max_(i=1..k) A_i P_(k-i))` (`A_i` the largest `|coefficient i|`
    /// of the target; `P_k = sigma^k` for a target with time scale sigma), coefficient `k`
    /// of an angle is off by at most `ERROR_GAIN_ANGLE eps P_k / (m1^(k+1) g)` and of a
    /// translation by `ERROR_GAIN_TRANSLATION eps P_k / (m1^(k+2) g)`; the estimate is the largest
    /// of these divided by `max(1, |coefficient|)`, times `max(1, (ERROR_PARALLEL_SINE /
    /// s)^2.5)` with `s = min(|u1 x u2|, |u2 x u3|)`, and for translations times
    /// `max(1, L / ERROR_LENGTH_SCALE)` with the length `L = max(|m_i|, |D_0|)` (the lines'
    /// moments and the order-0 dual parts of the target: rounding in the dual parts is
    /// relative to them). A branch whose estimate exceeds
    /// [`VALID_TOL`] loses REGULAR (if `m1 <= g`) or NONDEGENERATE (if `g < m1`), so a
    /// valid branch (status 15) is accurate to `VALID_TOL` relative to `max(1, |x|)`.
    ///
    /// Precision: `eps` is `T::epsilon()` ([`Real::epsilon`]) and the tolerance
    /// [`valid_tol`]`(eps)`, so over `f32` (or a kernel traced for `float`) the bound uses
    /// f32's epsilon and a valid branch is accurate to [`VALID_TOL_F32`]. The fixed
    /// tolerances on real parts (REACHABLE_TOL, ...) are not scaled: below f32's
    /// rounding they only make the f32 tests stricter.
    pub fn inverse_raw<const K: usize>(&self, target: &DualTensor<T, K>) -> RawSolution<T, K> {
        let p = self.solve(target);
        let e = p.estimate;
        RawSolution {
            status: [0, 1].map(|b| p.status_word(e[b], p.finite[b])),
            joints: p.joints,
            error: e,
        }
    }

    /// The closed-form inverse with a running error analysis: the same computation as
    /// [`Chain3C::inverse_raw`] over [`Tracked`] scalars, so that every output coefficient
    /// carries a first-order bound on its rounding error, and the status decided on those
    /// bounds instead of the conditioning estimate.
    ///
    /// `joints` are bit-equal to `inverse_raw`'s. `error[b]` is the largest
    /// `bound / max(1, |x|)` over the branch's coefficients (infinite where a bound is
    /// NaN or infinite: an operand's error interval reached a singularity); a branch
    /// whose error exceeds [`valid_tol`] loses REGULAR or NONDEGENERATE by the same rule
    /// as `inverse_raw`. The bound follows the actual values, so it is typically 10 to
    /// 10^5 times sharper than the conditioning estimate (README, "Honest status"), at
    /// about 4.5 times the operations.
    pub fn inverse_tracked_raw<const K: usize>(
        &self,
        target: &DualTensor<T, K>,
    ) -> RawSolution<T, K> {
        let tracked = Chain3C::new_unchecked(self.lines.map(|l| {
            Line::new_unchecked(
                l.direction().map(Tracked::exact),
                l.moment().map(Tracked::exact),
            )
        }));
        let target = DualTensor(target.0.map(|row| {
            row.map(|h| {
                Hmd::from_coefficients(h.re.c.map(Tracked::exact), h.du.c.map(Tracked::exact))
            })
        }));
        let p = tracked.solve(&target);
        let flags = Parts {
            joints: [[Hmd::<T, K>::zero(); 3]; 2],
            finite: p.finite.map(|f| f.value),
            reachable: p.reachable.value,
            regular: p.regular.value,
            nondegenerate: p.nondegenerate.value,
            near_degenerate: p.near_degenerate.value,
            estimate: [T::zero(); 2],
        };
        let infinity = T::from_f64(f64::INFINITY);
        let error = p.joints.map(|branch| {
            let mut worst = T::zero();
            for j in &branch {
                for x in j.re.c.iter().chain(j.du.c.iter()) {
                    let r = x.relative_bound();
                    // A NaN bound (0 / 0 at a singular operand) counts as infinite.
                    worst = worst.max(r.finite_flag().select(r, infinity));
                }
            }
            worst
        });
        RawSolution {
            status: [0, 1].map(|b| flags.status_word(error[b], flags.finite[b])),
            joints: p.joints.map(|branch| {
                branch.map(|j| {
                    Hmd::from_coefficients(j.re.c.map(|x| x.value), j.du.c.map(|x| x.value))
                })
            }),
            error,
        }
    }

    /// Algorithm 1 and the quantities the status is assembled from (see `inverse_raw`).
    fn solve<const K: usize>(&self, target: &DualTensor<T, K>) -> Parts<T, K> {
        let [l1, l2, l3] = self.lines;
        // Constants of the chain, in order-0 HMD arithmetic.
        let (u1, u2, u3) = (
            l1.to_vector::<1>(),
            l2.to_vector::<1>(),
            l3.to_vector::<1>(),
        );
        let a0 = u2.cross(&u1).dot(&u2.cross(&u3)); // (25)
        let b0 = u1.triple(&u2, &u3); // (26)
        let k0 = u1.dot(&u2).mul_hmd(&u2.dot(&u3)); // u1 (u2 (x) u2) u3
        let r0 = a0.square() + b0.square(); // a^2 + b^2
        let r2 = lift::<T, K>(r0);

        let w1 = l3.image(target); // (33) w1 = R u3
        let w3 = l1.image(&target.transpose()); // (36) w3 = R^T u1
        let c = l1.dot(&w1) - lift::<T, K>(k0); // (27)
        let mut dd = r2 - c.square(); // (29) d^2 = a^2 + b^2 - c^2
        let d_sq = dd.re.c[0];
        dd.re.c[0] = d_sq.max(T::zero());
        let d = dd.sqrt();

        // Status bits shared by both branches, on real parts.
        let (cr, rr) = (c.real(), r0.re.c[0]);
        let reachable = (cr * cr).le_flag(rr + rr * T::from_f64(REACHABLE_TOL));
        let regular = (rr * T::from_f64(REGULAR_TOL)).lt_flag(d_sq);
        let wr = w1.real();
        let ur = l1.direction();
        let x = [
            ur[1] * wr[2] - ur[2] * wr[1],
            ur[2] * wr[0] - ur[0] * wr[2],
            ur[0] * wr[1] - ur[1] * wr[0],
        ];
        let nondegenerate =
            T::from_f64(NONDEGENERATE_TOL).lt_flag(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        // The Main Theorem's axis conditions (unit lines, u2 not parallel to u1 or u3) as a
        // flag: lines that fail them (runtime axes, or a chain built unchecked) have no
        // regular, nondegenerate branch. 1 for a chain from `Chain3C::new`, and folded away
        // in kernels with constant axes.
        let axes = AxisMeasures::of(&self.lines);
        let axes_ok = axes.all_hold();
        let (regular, nondegenerate) = (regular * axes_ok, nondegenerate * axes_ok);

        let u1xw1 = l1.cross(&w1);
        let u3xw3 = l3.cross(&w3);
        // (31)-(32), (35) by Rodrigues' formula on vectors, with s = sin(alpha2) and
        // v = 1 - cos(alpha2):
        //   v1 = R2 u3   = u3 + s (u2 x u3) + v u2 x (u2 x u3),
        //   v3 = R2^T u1 = u1 + s (u1 x u2) + v u2 x (u2 x u1).
        // The arguments of (34) and (37) are then affine in s and v, f0 + f1 s + f2 v, with
        // coefficients that depend on the chain and the target only:
        //   (34) <u1, v1, w1> = -(u1 x v1) . z1,  (u1 x v1) . (u1 x w1);
        //   (37) <u3, w3, v3> =  (u3 x v3) . z3,  (u3 x v3) . (u3 x w3),
        // with z1 = u1 x (u1 x w1) = -(w1 projected off u1), z3 likewise (the ordinates
        // by u . (p x q) = -p . (u x q), equal to -v1 . (u1 x w1) and v3 . (u3 x w3) in exact
        // arithmetic). Near R u3 = +-u1 both factors are O(|u1 x R u3|) with rounding-size
        // errors, so the ordinate's error is O(eps |u1 x R u3|), not O(eps): alpha1 and
        // alpha3 lose eps / |u1 x R u3| (the problem's own conditioning), not its square.
        //
        // (28) is alpha2 = atan2(Y, X) with Y = b c +- a d, X = a c -+ b d, and
        // X^2 + Y^2 = (c^2 + d^2)(a^2 + b^2) = r^2 with r = a^2 + b^2 (29), an identity of
        // HMD numbers wherever d^2 = r - c^2 is not clamped (where it is, d's derivatives
        // are infinite). So s = Y / r and v = 1 - X / r, without sin and cos, and
        //   f0 + f1 s + f2 v = F + c G +- d H,
        //   F = f0 + f2,  G = (b f1 - a f2) / r,  H = (a f1 + b f2) / r:
        // F, G, H are again dot products with constant vectors, and F + c G and d H serve
        // both branches (two HMD products per argument instead of four).
        let p1 = u2.cross(&u3);
        let v1_terms = [u3, p1, u2.cross(&p1)];
        let v3_terms = [u1, u1.cross(&u2), u2.cross(&u2.cross(&u1))];
        let (ar, br) = (a0.div_hmd(&r0), b0.div_hmd(&r0));
        // The constant vectors of F, G, H for the terms [e0, e1, e2] of v1 or v3.
        let fgh = |u: &DualVector<T, 1>, e: &[DualVector<T, 1>; 3]| {
            let q = e.map(|e| u.cross(&e));
            [
                q[0].add(&q[2]),
                q[1].scale(&br).sub(&q[2].scale(&ar)),
                q[1].scale(&ar).add(&q[2].scale(&br)),
            ]
        };
        let (q1, q3) = (fgh(&u1, &v1_terms), fgh(&u3, &v3_terms));
        let z1 = l1.cross(&u1xw1);
        let z3 = l3.cross(&u3xw3);
        let y1 = q1.map(|q| -z1.dot_constant(&q));
        let x1 = q1.map(|q| u1xw1.dot_constant(&q));
        let y3 = q3.map(|q| z3.dot_constant(&q));
        let x3 = q3.map(|q| u3xw3.dot_constant(&q));
        // [F + c G, d H] of one argument.
        let shared = |f: &[Hmd<T, K>; 3]| [f[0] + c.mul_hmd(&f[1]), d.mul_hmd(&f[2])];
        let (y1, x1, y3, x3) = (shared(&y1), shared(&x1), shared(&y3), shared(&x3));

        let cb = c.mul_dual(b0.re.c[0], b0.du.c[0]);
        let ca = c.mul_dual(a0.re.c[0], a0.du.c[0]);
        let da = d.mul_dual(a0.re.c[0], a0.du.c[0]);
        let db = d.mul_dual(b0.re.c[0], b0.du.c[0]);
        // Every target coefficient enters FINITE, also those that meet only zeros of
        // constant axes (which the compiled kernels fold away and would never read).
        let target_sum = target.coefficient_sum();
        // Re(X^2 + Y^2) = Re(r^2) = r_0^2 (the identity above): the norm of (28)'s atan2
        // is a constant, so its series has no convolution with the norm's.
        let norm2 = Multidual::constant(rr * rr);
        // One branch: `sign` is +1 for the primary solution (the upper signs of (28)).
        let branch = |y: Hmd<T, K>, x: Hmd<T, K>, sign: bool| {
            let pick = |f: &[Hmd<T, K>; 2]| if sign { f[0] + f[1] } else { f[0] - f[1] };
            let alpha2 = y.atan2_with_norm(&x, &norm2); // (28)
            let alpha1 = pick(&y1).atan2(&pick(&x1)); // (32)-(34)
            let alpha3 = pick(&y3).atan2(&pick(&x3)); // (35)-(37)
            let joints = [alpha1, alpha2, alpha3];
            let mut sum = target_sum;
            for j in &joints {
                for k in 0..K {
                    sum += j.re.c[k] + j.du.c[k];
                }
            }
            (joints, sum.finite_flag())
        };
        let (j0, f0) = branch(cb + da, ca - db, true);
        let (j1, f1) = branch(cb - da, ca + db, false);
        // Error estimate (see `inverse_raw`'s docs): conditioning m1 = d / sqrt(a^2 + b^2)
        // (Eq. 29), g = |u1 x R u3| (22), and the time scale sigma of the target.
        let m1 = (dd.re.c[0] / rr).sqrt();
        let g = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        // Length scale of the translations: rounding in the dual parts is relative to the
        // largest length in the computation, the lines' distances from the origin |m|
        // and the target's translation (the dual parts of its order-0 coefficients).
        let mut length = T::zero();
        for l in &self.lines {
            for m in l.moment() {
                length = length.max(m.abs());
            }
        }
        for h in target.0.iter().flatten() {
            length = length.max(h.du.c[0].abs());
        }
        // Growth of the target's coefficients without roots (no ln/exp in kernels): the
        // majorant P_0 = 1, P_k = max(P_(k-1), max_(i=1..k) A_i P_(k-i)) with A_i the
        // largest |coefficient i| of the target; P_k = sigma^k when A_i = sigma^i.
        let mut amax = [T::zero(); K];
        for (k, ak) in amax.iter_mut().enumerate().skip(1) {
            for h in target.0.iter().flatten() {
                *ak = ak.max(h.re.c[k].abs()).max(h.du.c[k].abs());
            }
        }
        let mut growth = [T::one(); K];
        for k in 1..K {
            let mut pk = growth[k - 1];
            for i in 1..=k {
                pk = pk.max(amax[i] * growth[k - i]);
            }
            growth[k] = pk;
        }
        let high_order = if K >= 9 { ERROR_GAIN_HIGH_ORDER } else { 1.0 };
        // Nearly parallel consecutive axes: (ERROR_PARALLEL_SINE / s)^2.5, at least 1.
        let q = T::from_f64(ERROR_PARALLEL_SINE) / axes.sine_12.min(axes.sine_23);
        let parallel = (q * q * q.sqrt()).max(T::one());
        let eps_g = T::from_f64(T::epsilon() * high_order) * parallel / g;
        let gain_translation = T::from_f64(ERROR_GAIN_TRANSLATION)
            * (length * T::from_f64(1.0 / ERROR_LENGTH_SCALE)).max(T::one());
        // The translation bound at order k is the angle bound's `gain_translation /
        // (ERROR_GAIN_ANGLE m1)` times, so the larger of the two ratios at k is
        // `angle bound / min(lre, ldu sigma)` with `sigma = ERROR_GAIN_ANGLE m1 /
        // gain_translation`: one division per order and branch instead of two.
        let inv_m1 = T::one() / m1;
        let sigma = m1 * T::from_f64(ERROR_GAIN_ANGLE) / gain_translation;
        let estimate = |j: &[Hmd<T, K>; 3]| {
            // p = 1 / m1^(k+1), by products of 1 / m1: the angle bound at k is gain P_k p.
            let mut p = inv_m1;
            let mut worst = T::zero();
            for (k, gk) in growth.iter().enumerate() {
                let bound = p * *gk * T::from_f64(ERROR_GAIN_ANGLE);
                // max over the joints of b / max(|x|, 1) is b / (the least max(|x|, 1)):
                // b >= 0 (or NaN, ignored by max either way) and rounded division is
                // monotone, so the same number with one division instead of three
                // (divisions are the slowest operation on SIMD lanes).
                let floor1 = |x: T| x.abs().max(T::one());
                let (mut lre, mut ldu) = (floor1(j[0].re.c[k]), floor1(j[0].du.c[k]));
                for h in &j[1..] {
                    lre = lre.min(floor1(h.re.c[k]));
                    ldu = ldu.min(floor1(h.du.c[k]));
                }
                worst = worst.max(bound / lre.min(ldu * sigma));
                p *= inv_m1;
            }
            worst * eps_g
        };
        Parts {
            joints: [j0, j1],
            finite: [f0, f1],
            reachable,
            regular,
            nondegenerate,
            near_degenerate: g.lt_flag(m1),
            estimate: [estimate(&j0), estimate(&j1)],
        }
    }
}

/// Algorithm 1's branches and the flags their status words are assembled from, all
/// arithmetic values (1 or 0) so that the assembly is branch-free.
struct Parts<T, const K: usize> {
    joints: [[Hmd<T, K>; 3]; 2],
    /// Per branch: every coefficient of the target and the joints finite.
    finite: [T; 2],
    reachable: T,
    regular: T,
    nondegenerate: T,
    /// `g < m1`: the target is nearer the degenerate set than the singular one.
    near_degenerate: T,
    /// The conditioning estimate of each branch (see `inverse_raw`).
    estimate: [T; 2],
}

impl<T: Real, const K: usize> Parts<T, K> {
    /// The status word of a branch with error estimate `e` and finite flag `fin`:
    /// order-aware REGULAR / NONDEGENERATE, an inaccurate branch losing the bit of the set
    /// it is nearer to (REGULAR when m1 <= g, NONDEGENERATE when g < m1).
    fn status_word(&self, e: T, fin: T) -> T {
        let tol = T::from_f64(valid_tol(T::epsilon()));
        let accurate = e.le_flag(tol);
        let inaccurate = T::one() - accurate;
        let reg = self.regular * (accurate + inaccurate * self.near_degenerate);
        let nondeg =
            self.nondegenerate * (accurate + inaccurate * (T::one() - self.near_degenerate));
        self.reachable
            + reg * T::from_f64(Status::REGULAR.0 as f64)
            + nondeg * T::from_f64(Status::NONDEGENERATE.0 as f64)
            + fin * T::from_f64(Status::FINITE.0 as f64)
    }
}

impl Chain3C<f64> {
    /// A chain from three lines, checking the Main Theorem's axis conditions
    /// `Re(u2 x u1) != 0` and `Re(u2 x u3) != 0`.
    pub fn new(lines: [Line<f64>; 3]) -> Result<Self, ChainError> {
        let m = AxisMeasures::of(&lines);
        if let Some(i) = (0..3).find(|&i| !m.is_unit(i)) {
            return Err(ChainError::NotUnitLine {
                joint: i + 1,
                error: m.unit_error[i],
            });
        }
        for (second, sine) in [(2, m.sine_12), (3, m.sine_23)] {
            if !AxisMeasures::not_parallel(sine) {
                return Err(ChainError::ParallelAxes {
                    first: second - 1,
                    second,
                    sine,
                });
            }
        }
        Ok(Chain3C { lines })
    }

    /// Forward kinematics on the hyper-state (Eq. 17).
    pub fn forward<const K: usize>(&self, joints: &[Hmd<f64, K>; 3]) -> HyperState<K> {
        HyperState::from_tensor_unchecked(self.forward_tensor(joints))
    }

    /// The raw inverse kernel over `f64`: both branches and the status words.
    pub fn inverse_kernel<const K: usize>(
        &self,
        target: &DualTensor<f64, K>,
    ) -> ([[Hmd<f64, K>; 3]; 2], [u32; 2]) {
        let raw = self.inverse_raw(target);
        (raw.joints, raw.status_bits())
    }

    /// How well conditioned the inverse is at `target`, from real parts: the distance to
    /// the singular set `d = 0` (Eq. 29) and to the degenerate set `R u3 = +-u1` (22).
    ///
    /// Near either set the higher-order coefficients lose accuracy roughly by a factor
    /// `1 / min` per order, while the status bits use fixed tolerances: at high orders,
    /// check this (or the branch's `fk_residual`) before trusting the last coefficients.
    pub fn conditioning<const K: usize>(&self, target: &HyperState<K>) -> Conditioning {
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let [u1, u2, u3] = self.lines.map(|l| l.direction());
        let r = target.tensor().real();
        let w1 = [0, 1, 2].map(|i| dot(r[i], u3)); // (33) on real parts
        let (a, b) = (dot(cross(u2, u1), cross(u2, u3)), dot(u1, cross(u2, u3))); // (25), (26)
        let c = dot(u1, w1) - dot(u1, u2) * dot(u2, u3); // (27)
        let rr = a * a + b * b;
        let x = cross(u1, w1);
        Conditioning {
            regular: ((rr - c * c).max(0.0) / rr).sqrt(),
            nondegenerate: dot(x, x).sqrt(),
        }
    }

    /// The closed-form inverse on a validated hyper-state: both branches with status,
    /// error estimate and forward-kinematics residual. Status and estimate are
    /// [`Chain3C::inverse_raw`]'s conditioning rule, as in the emitted `ik` kernels;
    /// [`Chain3C::inverse_tracked`] is the sharper rule.
    pub fn inverse<const K: usize>(&self, target: &HyperState<K>) -> Solution<K> {
        self.solution(target, self.inverse_raw(target.tensor()))
    }

    /// [`Chain3C::inverse`] with status and estimate from the running error bound
    /// ([`Chain3C::inverse_tracked_raw`]): far fewer accurate branches rejected, at about
    /// 4.5 times the operations; the joints are the same bits. What `hmd solve` and
    /// `hmd trajectory` report.
    pub fn inverse_tracked<const K: usize>(&self, target: &HyperState<K>) -> Solution<K> {
        self.solution(target, self.inverse_tracked_raw(target.tensor()))
    }

    fn solution<const K: usize>(
        &self,
        target: &HyperState<K>,
        raw: RawSolution<f64, K>,
    ) -> Solution<K> {
        let status = raw.status_bits();
        let branch = |i: usize| {
            let joints = raw.joints[i];
            Branch {
                joints,
                status: Status(status[i]),
                error_estimate: raw.error[i],
                fk_residual: residual(&self.forward_tensor(&joints), target.tensor()),
            }
        };
        Solution {
            branches: [branch(0), branch(1)],
        }
    }
}

impl<const K: usize> Solution<K> {
    /// A placeholder to fill a batch's output buffer before [`Chain3C::inverse_many`]:
    /// zero joints, no status bit set (invalid), infinite error and residual.
    pub fn placeholder() -> Self {
        let b = Branch {
            joints: [Hmd::zero(); 3],
            status: Status(0),
            error_estimate: f64::INFINITY,
            fk_residual: f64::INFINITY,
        };
        Solution { branches: [b, b] }
    }
}

/// Batch entry points: one call for `n` items, `out[i]` the single call's result for item
/// `i` (the same code, so bit-identical), lengths checked first; nothing allocated.
impl Chain3C<f64> {
    /// [`Chain3C::inverse`] of every target: `out[i] = self.inverse(&targets[i])`.
    pub fn inverse_many<const K: usize>(
        &self,
        targets: &[HyperState<K>],
        out: &mut [Solution<K>],
    ) -> Result<(), BatchLengthError> {
        BatchLengthError::check("out", out.len(), "targets", targets.len())?;
        for (t, o) in targets.iter().zip(out.iter_mut()) {
            *o = self.inverse(t);
        }
        Ok(())
    }

    /// [`Chain3C::forward_tensor`] of every joint triple: `out[i]` the tip tensor of
    /// `joints[i]`.
    pub fn forward_many<const K: usize>(
        &self,
        joints: &[[Hmd<f64, K>; 3]],
        out: &mut [DualTensor<f64, K>],
    ) -> Result<(), BatchLengthError> {
        BatchLengthError::check("out", out.len(), "joints", joints.len())?;
        for (j, o) in joints.iter().zip(out.iter_mut()) {
            *o = self.forward_tensor(j);
        }
        Ok(())
    }

    /// [`Chain3C::inverse_many`] on `threads` scoped threads (0: the available
    /// parallelism), each solving one contiguous chunk; the kernel allocates nothing, but
    /// spawning the threads allocates their stacks (use it for large batches: a spawn costs
    /// microseconds). One thread or at most one target runs on the caller's thread.
    #[cfg(feature = "std")]
    pub fn inverse_many_par<const K: usize>(
        &self,
        threads: usize,
        targets: &[HyperState<K>],
        out: &mut [Solution<K>],
    ) -> Result<(), BatchLengthError> {
        BatchLengthError::check("out", out.len(), "targets", targets.len())?;
        par_chunks(threads, targets, out, |t, o| self.inverse_many(t, o))
    }

    /// [`Chain3C::inverse_many_par`] with [`Chain3C::inverse_tracked`]: `out[i] =
    /// self.inverse_tracked(&targets[i])`.
    #[cfg(feature = "std")]
    pub fn inverse_tracked_many_par<const K: usize>(
        &self,
        threads: usize,
        targets: &[HyperState<K>],
        out: &mut [Solution<K>],
    ) -> Result<(), BatchLengthError> {
        par_map(threads, targets, out, |t| self.inverse_tracked(t))
    }

    /// [`Chain3C::forward_many`] on `threads` scoped threads (0: the available
    /// parallelism), as [`Chain3C::inverse_many_par`].
    #[cfg(feature = "std")]
    pub fn forward_many_par<const K: usize>(
        &self,
        threads: usize,
        joints: &[[Hmd<f64, K>; 3]],
        out: &mut [DualTensor<f64, K>],
    ) -> Result<(), BatchLengthError> {
        BatchLengthError::check("out", out.len(), "joints", joints.len())?;
        par_chunks(threads, joints, out, |j, o| self.forward_many(j, o))
    }
}

/// `seq` on `threads` scoped threads (0: the available parallelism), one contiguous chunk
/// of `items` and the matching chunk of `out` each (their lengths already checked equal);
/// one thread or at most one item runs on the caller's thread.
#[cfg(feature = "std")]
pub(crate) fn par_chunks<I: Sync, O: Send>(
    threads: usize,
    items: &[I],
    out: &mut [O],
    seq: impl Fn(&[I], &mut [O]) -> Result<(), BatchLengthError> + Sync,
) -> Result<(), BatchLengthError> {
    let threads = if threads == 0 {
        std::thread::available_parallelism().map_or(1, |t| t.get())
    } else {
        threads
    };
    if threads <= 1 || items.len() <= 1 {
        return seq(items, out);
    }
    let chunk = items.len().div_ceil(threads);
    let seq = &seq;
    std::thread::scope(|s| {
        for (i, o) in items.chunks(chunk).zip(out.chunks_mut(chunk)) {
            s.spawn(move || seq(i, o));
        }
    });
    Ok(())
}

/// `out[i] = f(&items[i])` on `threads` scoped threads as [`par_chunks`], the lengths
/// checked first (`out` against `items`, named in the error).
#[cfg(feature = "std")]
pub(crate) fn par_map<I: Sync, O: Send>(
    threads: usize,
    items: &[I],
    out: &mut [O],
    f: impl Fn(&I) -> O + Sync,
) -> Result<(), BatchLengthError> {
    BatchLengthError::check("out", out.len(), "targets", items.len())?;
    par_chunks(threads, items, out, |t, o| {
        for (t, o) in t.iter().zip(o.iter_mut()) {
            *o = f(t);
        }
        Ok(())
    })
}

/// Largest absolute coefficient difference between two tensors (infinite if not finite).
pub fn residual<const K: usize>(a: &DualTensor<f64, K>, b: &DualTensor<f64, K>) -> f64 {
    let mut worst = 0.0f64;
    for (x, y) in a.0.iter().flatten().zip(b.0.iter().flatten()) {
        for k in 0..K {
            for e in [x.re.c[k] - y.re.c[k], x.du.c[k] - y.du.c[k]] {
                if !e.is_finite() {
                    return f64::INFINITY;
                }
                worst = worst.max(e.abs());
            }
        }
    }
    worst
}
