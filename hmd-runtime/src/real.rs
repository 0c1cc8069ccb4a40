//! The scalar trait every algorithm of the crate is generic over.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real scalar domain: `f64`, `f32`, or a symbolic scalar that records operations.
///
/// The trait is a bundle: arithmetic by value, constants from `f64`, the elementary
/// functions the HMD recurrences need, and comparisons that return a value of the
/// domain (`1` or `0`) so that status flags are computed without branching and can be
/// traced by a symbolic implementation.
pub trait Real:
    Copy
    + Debug
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// The constant `x` in this domain.
    fn from_f64(x: f64) -> Self;
    /// Zero.
    fn zero() -> Self {
        Self::from_f64(0.0)
    }
    /// One.
    fn one() -> Self {
        Self::from_f64(1.0)
    }
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine and cosine together.
    fn sin_cos(self) -> (Self, Self);
    /// Four-quadrant arctangent of `self / x` (`self` is the ordinate).
    fn atan2(self, x: Self) -> Self;
    /// Natural exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// The larger of two values.
    fn max(self, other: Self) -> Self;
    /// The smaller of two values.
    fn min(self, other: Self) -> Self;
    /// `1` if `self < other`, else `0`.
    fn lt_flag(self, other: Self) -> Self;
    /// `1` if `self <= other`, else `0`.
    fn le_flag(self, other: Self) -> Self;
    /// `1` if `self` is neither infinite nor NaN, else `0`.
    fn finite_flag(self) -> Self;
    /// `if_true` where `self != 0`, else `if_false` (a select, not a branch).
    fn select(self, if_true: Self, if_false: Self) -> Self;
    /// Sine.
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    /// Cosine.
    fn cos(self) -> Self {
        self.sin_cos().1
    }
    /// Machine epsilon of the floating-point format this domain computes in (for a
    /// symbolic scalar: the format of the kernel being traced). The IK's error estimate
    /// and validity tolerance scale with it (see `Chain3C::inverse_raw`).
    fn epsilon() -> f64 {
        f64::EPSILON
    }
}

macro_rules! impl_real_for_float {
    ($t:ty) => {
        impl Real for $t {
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                <$t>::sin_cos(self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                <$t>::atan2(self, x)
            }
            #[inline(always)]
            fn exp(self) -> Self {
                <$t>::exp(self)
            }
            #[inline(always)]
            fn ln(self) -> Self {
                <$t>::ln(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                <$t>::max(self, other)
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                <$t>::min(self, other)
            }
            #[inline(always)]
            fn lt_flag(self, other: Self) -> Self {
                ((self < other) as u8) as $t
            }
            #[inline(always)]
            fn le_flag(self, other: Self) -> Self {
                ((self <= other) as u8) as $t
            }
            #[inline(always)]
            fn finite_flag(self) -> Self {
                (<$t>::is_finite(self) as u8) as $t
            }
            #[inline(always)]
            fn select(self, if_true: Self, if_false: Self) -> Self {
                if self != 0.0 {
                    if_true
                } else {
                    if_false
                }
            }
            #[inline(always)]
            fn sin(self) -> Self {
                <$t>::sin(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                <$t>::cos(self)
            }
            #[inline(always)]
            fn epsilon() -> f64 {
                <$t>::EPSILON as f64
            }
        }
    };
}

impl_real_for_float!(f64);
impl_real_for_float!(f32);

#[cfg(test)]
mod tests {
    use super::*;

    fn flags<T: Real>(a: T, b: T) -> (T, T) {
        (a.lt_flag(b), a.le_flag(b))
    }

    #[test]
    fn comparisons_are_values() {
        assert_eq!(flags(1.0f64, 2.0), (1.0, 1.0));
        assert_eq!(flags(2.0f64, 2.0), (0.0, 1.0));
        assert_eq!(flags(3.0f32, 2.0), (0.0, 0.0));
        assert_eq!(f64::NAN.finite_flag(), 0.0);
        assert_eq!(f64::INFINITY.finite_flag(), 0.0);
        assert_eq!(1.5f64.finite_flag(), 1.0);
        assert_eq!(Real::select(0.0f64, 1.0, 2.0), 2.0);
        assert_eq!(Real::select(-3.0f64, 1.0, 2.0), 1.0);
    }

    #[test]
    fn epsilon_is_the_formats() {
        assert_eq!(<f64 as Real>::epsilon(), 2f64.powi(-52));
        assert_eq!(<f32 as Real>::epsilon(), 2f64.powi(-23));
        assert_eq!(crate::valid_tol(<f64 as Real>::epsilon()), crate::VALID_TOL);
        assert_eq!(
            crate::valid_tol(<f32 as Real>::epsilon()),
            crate::VALID_TOL_F32
        );
    }
}
