//! The axis conditions of a 3C chain (unit lines, and the Main Theorem's
//! `Re(u2 x u1) != 0`, `Re(u2 x u3) != 0`), in one place: [`AxisMeasures`] computes the
//! measured quantities over any [`Real`], [`Chain3C::new`](crate::Chain3C::new) turns them
//! into typed errors, and [`axes_flags`] into branch-free flags (traced by `hmd-codegen`
//! into the `P_check_axes` kernel of runtime-axes headers).

use crate::{Line, Real};

/// Tolerance on `| |u| - 1 |` and `|u . m|` of each joint line of a chain.
pub const UNIT_LINE_TOL: f64 = 1e-9;
/// [`UNIT_LINE_TOL`] of the branch-free [`axes_flags`] in single precision (`f32`, or a
/// kernel traced for `float`): axes rounded to f32 are unit only to about 1e-7.
pub const UNIT_LINE_TOL_F32: f64 = 1e-5;
/// Axis condition of the Main Theorem: `|Re(u2 x u1)|` and `|Re(u2 x u3)|` must exceed this.
pub const AXIS_PARALLEL_TOL: f64 = 1e-9;

/// Bit of [`axes_flags`]: the three lines are unit lines (within [`UNIT_LINE_TOL`]).
pub const AXES_UNIT: u32 = 1;
/// Bit of [`axes_flags`]: `u2` is not parallel to `u1` (beyond [`AXIS_PARALLEL_TOL`]).
pub const AXES_U1_U2: u32 = 2;
/// Bit of [`axes_flags`]: `u2` is not parallel to `u3` (beyond [`AXIS_PARALLEL_TOL`]).
pub const AXES_U2_U3: u32 = 4;
/// All bits of [`axes_flags`]: the lines make a chain the closed-form inverse applies to.
pub const AXES_VALID: u32 = AXES_UNIT | AXES_U1_U2 | AXES_U2_U3;

/// The quantities the axis conditions compare with their tolerances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisMeasures<T> {
    /// Per joint, `max(| |u| - 1 |, |u . m|)`: how far the line is from a unit line.
    pub unit_error: [T; 3],
    /// `|u2 x u1|`, the sine of the angle between the first two directions.
    pub sine_12: T,
    /// `|u2 x u3|`, the sine of the angle between the last two directions.
    pub sine_23: T,
}

fn dot<T: Real>(x: [T; 3], y: [T; 3]) -> T {
    x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
}

fn sine<T: Real>(x: [T; 3], y: [T; 3]) -> T {
    let c = [
        x[1] * y[2] - x[2] * y[1],
        x[2] * y[0] - x[0] * y[2],
        x[0] * y[1] - x[1] * y[0],
    ];
    dot(c, c).sqrt()
}

/// How far a line is from a unit line: `max(| |u| - 1 |, |u . m|)`, infinite where a
/// coordinate is NaN or infinite (so that it fails [`UNIT_LINE_TOL`] however compared).
pub fn unit_line_error<T: Real>(line: &Line<T>) -> T {
    let (u, m) = (line.direction(), line.moment());
    let (length, orthogonal) = ((dot(u, u).sqrt() - T::one()).abs(), dot(u, m).abs());
    // `max` drops a NaN operand (IEEE maxNum), hence the finite test of the sum.
    (length + orthogonal)
        .finite_flag()
        .select(length.max(orthogonal), T::from_f64(f64::INFINITY))
}

impl<T: Real> AxisMeasures<T> {
    /// The measures of three lines (base to tip), which need not be unit lines.
    pub fn of(lines: &[Line<T>; 3]) -> Self {
        let unit_error = lines.map(|l| unit_line_error(&l));
        let d = lines.map(|l| l.direction());
        AxisMeasures {
            unit_error,
            sine_12: sine(d[1], d[0]),
            sine_23: sine(d[1], d[2]),
        }
    }

    /// The measures of 18 flat coordinates: 3 lines x `[direction[3], moment[3]]`.
    pub fn of_flat(axes: &[T; 18]) -> Self {
        let line = |i: usize| {
            let v = &axes[6 * i..6 * i + 6];
            Line::new_unchecked([v[0], v[1], v[2]], [v[3], v[4], v[5]])
        };
        Self::of(&[line(0), line(1), line(2)])
    }

    /// The conditions as branch-free flags: [`AXES_UNIT`] + [`AXES_U1_U2`] +
    /// [`AXES_U2_U3`] as a scalar. A NaN measure fails its condition.
    pub fn flags(&self) -> T {
        let [unit, u1_u2, u2_u3] = self.conditions();
        unit * T::from_f64(AXES_UNIT as f64)
            + u1_u2 * T::from_f64(AXES_U1_U2 as f64)
            + u2_u3 * T::from_f64(AXES_U2_U3 as f64)
    }

    /// 1 where every condition holds ([`flags`](Self::flags) is `AXES_VALID`), else 0: the
    /// product of the flags, so that compiled status words take it as an `and`.
    pub fn all_hold(&self) -> T {
        let [unit, u1_u2, u2_u3] = self.conditions();
        unit * u1_u2 * u2_u3
    }

    /// The flags of the three conditions (unit lines, u1 x u2 and u2 x u3 not parallel).
    fn conditions(&self) -> [T; 3] {
        let tol = T::from_f64(if T::epsilon() <= f64::EPSILON {
            UNIT_LINE_TOL
        } else {
            UNIT_LINE_TOL_F32
        });
        let unit = self.unit_error[0].le_flag(tol)
            * self.unit_error[1].le_flag(tol)
            * self.unit_error[2].le_flag(tol);
        let parallel = T::from_f64(AXIS_PARALLEL_TOL);
        [
            unit,
            parallel.lt_flag(self.sine_12),
            parallel.lt_flag(self.sine_23),
        ]
    }
}

impl AxisMeasures<f64> {
    /// Whether joint `joint` (0-based) is a unit line (false for NaN).
    pub fn is_unit(&self, joint: usize) -> bool {
        self.unit_error[joint] <= UNIT_LINE_TOL
    }

    /// Whether a sine passes the Main Theorem's condition (false for NaN).
    pub fn not_parallel(sine: f64) -> bool {
        sine > AXIS_PARALLEL_TOL
    }
}

/// The axis conditions of [`Chain3C::new`](crate::Chain3C::new) over any [`Real`], as
/// branch-free flags of 18 flat coordinates (3 lines x `[direction[3], moment[3]]`, base to
/// tip): [`AXES_VALID`] when they make a chain the inverse applies to. Same tolerances and
/// NaN semantics as `Chain3C::new`, which computes the same [`AxisMeasures`].
pub fn axes_flags<T: Real>(axes: &[T; 18]) -> T {
    AxisMeasures::of_flat(axes).flags()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec;

    /// `all_hold` is 1 exactly where `flags` has every bit: valid, parallel, antiparallel,
    /// non-unit and NaN lines.
    #[test]
    fn all_hold_is_every_flag() {
        let valid = [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            [0.0, 0.0, 1.0, 1.0, 0.0, 0.0],
        ];
        let mut cases = vec![valid];
        let mut parallel = valid;
        parallel[1] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        cases.push(parallel);
        let mut anti = valid;
        anti[2] = [0.0, -1.0, 0.0, 0.0, 0.0, 0.0];
        cases.push(anti);
        let mut long = valid;
        long[0][0] = 1.5;
        cases.push(long);
        let mut skew_moment = valid;
        skew_moment[2][5] = 0.5;
        cases.push(skew_moment);
        for joint in 0..3 {
            for k in 0..6 {
                let mut nan = valid;
                nan[joint][k] = f64::NAN;
                cases.push(nan);
            }
        }
        let mut kinds = [0usize; 2];
        for c in cases {
            let flat: [f64; 18] = core::array::from_fn(|i| c[i / 6][i % 6]);
            let m = AxisMeasures::of_flat(&flat);
            let all = m.flags() == AXES_VALID as f64;
            assert_eq!(m.all_hold(), f64::from(u8::from(all)), "{c:?}");
            assert_eq!(axes_flags(&flat) == AXES_VALID as f64, all);
            kinds[usize::from(all)] += 1;
        }
        assert_eq!(kinds, [22, 1]);
    }
}
