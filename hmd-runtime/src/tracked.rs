//! A running error bound: a value with a bound on its accumulated rounding error, carried
//! through every operation (first-order forward error analysis, computed branch-free).

use crate::Real;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A value and a bound on its absolute error, `|exact - value| <= u * roundoffs` with `u =
/// epsilon / 2` the unit roundoff, where "exact" is the same computation in exact
/// arithmetic on the same inputs (Higham's running error bound, in units of `u` so that
/// no operation multiplies by it).
///
/// Every operation computes its value exactly as `T` would (so `value` is bit-equal to
/// the plain computation) and its bound from the operands' values and bounds plus the
/// rounding of the result: `|value|` for `+ - * /` and `sqrt`, `2 |value|` for `sin`,
/// `cos`, `atan2`, `exp`, `ln` (the C library's functions are accurate to about one ulp).
/// The propagation rules are the first-order terms of each operation's worst case over
/// the operands' error intervals (the products of two bounds, `O(u^2)`, are left out),
/// and a divisor or an `atan2` point within its bound of zero gives an infinite or NaN
/// bound. So the bound holds to first order in `u`: where it is small (the IK's status
/// decides at 1e-9) the neglected terms are ~1e-18. Comparisons give exact flags: a
/// decision taken on a value within its bound of a threshold is not tracked (the IK's
/// status tolerances are far from rounding size).
///
/// Running a kernel over `Tracked<f64>` (or tracing it over a symbolic scalar) yields
/// each output coefficient with its own bound: the running error analysis behind
/// [`Chain3C::inverse_tracked`](crate::Chain3C::inverse_tracked).
///
/// ```
/// use hmd_runtime::{Real, Tracked};
/// let x = Tracked::exact(1.0f64);
/// let y = Tracked::exact(1e-8f64);
/// // (1 + 1e-8) - 1 cancels: the result's bound is that of 1 + 1e-8, about 1e-16,
/// // which is 1e-8 relative to the result.
/// let z = (x + y) - x;
/// assert!(z.bound() > 0.0 && z.bound() < 3e-16);
/// assert!((z.value - 1e-8).abs() <= z.bound());
/// assert!(z.relative_bound() < 3e-16);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tracked<T> {
    /// The computed value, bit-equal to the same computation in `T`.
    pub value: T,
    /// Bound on `|exact - value|` in units of the unit roundoff `epsilon / 2`.
    pub roundoffs: T,
}

impl<T: Real> Tracked<T> {
    /// An exact input: bound zero.
    pub fn exact(value: T) -> Self {
        Tracked {
            value,
            roundoffs: T::zero(),
        }
    }

    /// The bound on `|exact - value|`.
    pub fn bound(self) -> T {
        self.roundoffs * T::from_f64(T::epsilon() * 0.5)
    }

    /// The bound relative to `max(1, |value|)`, the measure of the status rule.
    pub fn relative_bound(self) -> T {
        self.bound() / self.value.abs().max(T::one())
    }

    /// A result `value` whose operands contribute `roundoffs`, plus the rounding of
    /// `value` (one unit roundoff).
    fn rounded(value: T, roundoffs: T) -> Self {
        Tracked {
            value,
            roundoffs: roundoffs + value.abs(),
        }
    }

    /// [`Tracked::rounded`] for a C library function: two unit roundoffs (one ulp).
    fn rounded_libm(value: T, roundoffs: T) -> Self {
        let a = value.abs();
        Tracked {
            value,
            roundoffs: roundoffs + a + a,
        }
    }

    /// `y / max(x, 0)`: a quotient that is infinite when `x`, the distance of an operand
    /// interval from a singularity, is not positive.
    fn over_distance(y: T, x: T) -> T {
        y / x.max(T::zero())
    }
}

impl<T: Real> Add for Tracked<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::rounded(self.value + o.value, self.roundoffs + o.roundoffs)
    }
}

impl<T: Real> Sub for Tracked<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::rounded(self.value - o.value, self.roundoffs + o.roundoffs)
    }
}

impl<T: Real> Mul for Tracked<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        // |a' b' - a b| <= |a| eb + |b| ea (+ ea eb, second order).
        let r = self.value.abs() * o.roundoffs + o.value.abs() * self.roundoffs;
        Self::rounded(self.value * o.value, r)
    }
}

impl<T: Real> Div for Tracked<T> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        // |a'/b' - a/b| <= (ea + |a/b| eb) / (|b| - eb).
        let value = self.value / o.value;
        let r = Self::over_distance(
            self.roundoffs + value.abs() * o.roundoffs,
            o.value.abs() - o.bound(),
        );
        Self::rounded(value, r)
    }
}

impl<T: Real> Neg for Tracked<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Tracked {
            value: -self.value,
            roundoffs: self.roundoffs,
        }
    }
}

macro_rules! assign_ops {
    ($($tr:ident $f:ident $op:tt),*) => {$(
        impl<T: Real> $tr for Tracked<T> {
            fn $f(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    )*};
}
assign_ops!(AddAssign add_assign +, SubAssign sub_assign -, MulAssign mul_assign *, DivAssign div_assign /);

impl<T: Real> Real for Tracked<T> {
    fn from_f64(x: f64) -> Self {
        // Constants of the algorithm are the doubles written in it: exact.
        Self::exact(T::from_f64(x))
    }
    fn sqrt(self) -> Self {
        // |sqrt(a') - sqrt(a)| <= ea / (sqrt(a) + sqrt(a - ea)), and <= sqrt(ea): the
        // first is NaN for a = ea = 0, where min takes the second (0).
        let value = self.value.sqrt();
        let e = self.bound();
        let lower = (self.value - e).max(T::zero()).sqrt();
        let r = (self.roundoffs / (value + lower)).min(e.sqrt() / T::from_f64(T::epsilon() * 0.5));
        Self::rounded(value, r)
    }
    fn sin_cos(self) -> (Self, Self) {
        // |sin(a') - sin(a)| <= |cos a| ea (+ ea^2 / 2), and the same for cos with |sin a|.
        let (s, c) = self.value.sin_cos();
        (
            Self::rounded_libm(s, c.abs() * self.roundoffs),
            Self::rounded_libm(c, s.abs() * self.roundoffs),
        )
    }
    fn atan2(self, x: Self) -> Self {
        // The point (x, y) moves by at most delta = ex + ey; its angle by at most
        // delta / (r - delta), r = |(x, y)|.
        let value = self.value.atan2(x.value);
        let r = (x.value * x.value + self.value * self.value).sqrt();
        let delta = self.roundoffs + x.roundoffs;
        let distance = r - delta * T::from_f64(T::epsilon() * 0.5);
        Self::rounded_libm(value, Self::over_distance(delta, distance))
    }
    fn exp(self) -> Self {
        // |exp(a') - exp(a)| <= exp(a) ea (+ O(ea^2)).
        let value = self.value.exp();
        Self::rounded_libm(value, value * self.roundoffs)
    }
    fn ln(self) -> Self {
        // |ln(a') - ln(a)| <= ea / (a - ea).
        let r = Self::over_distance(self.roundoffs, self.value - self.bound());
        Self::rounded_libm(self.value.ln(), r)
    }
    fn abs(self) -> Self {
        Tracked {
            value: self.value.abs(),
            roundoffs: self.roundoffs,
        }
    }
    fn max(self, o: Self) -> Self {
        Tracked {
            value: self.value.max(o.value),
            roundoffs: self.roundoffs.max(o.roundoffs),
        }
    }
    fn min(self, o: Self) -> Self {
        Tracked {
            value: self.value.min(o.value),
            roundoffs: self.roundoffs.max(o.roundoffs),
        }
    }
    fn lt_flag(self, o: Self) -> Self {
        Self::exact(self.value.lt_flag(o.value))
    }
    fn le_flag(self, o: Self) -> Self {
        Self::exact(self.value.le_flag(o.value))
    }
    fn finite_flag(self) -> Self {
        Self::exact(self.value.finite_flag())
    }
    fn select(self, if_true: Self, if_false: Self) -> Self {
        Tracked {
            value: self.value.select(if_true.value, if_false.value),
            roundoffs: self.value.select(if_true.roundoffs, if_false.roundoffs),
        }
    }
    fn epsilon() -> f64 {
        T::epsilon()
    }
}
