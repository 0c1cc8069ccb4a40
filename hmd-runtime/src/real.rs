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
}

/// The float functions `Real` needs for `f64` and `f32`: std's inherent methods with the
/// `std` feature, the `libm` crate without it (the two may differ in the last unit in the
/// last place; the crate's documentation says so).
macro_rules! float_fns {
    ($t:ty, $sqrt:ident, $sin:ident, $cos:ident, $atan2:ident, $exp:ident, $ln:ident, $abs:ident, $hypot:ident, $pow:ident) => {
        #[cfg(feature = "std")]
        #[inline(always)]
        pub(crate) fn sqrt(x: $t) -> $t {
            <$t>::sqrt(x)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        pub(crate) fn sqrt(x: $t) -> $t {
            libm::$sqrt(x)
        }
        #[cfg(feature = "std")]
        #[inline(always)]
        pub(crate) fn sin(x: $t) -> $t {
            <$t>::sin(x)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        pub(crate) fn sin(x: $t) -> $t {
            libm::$sin(x)
        }
        #[cfg(feature = "std")]
        #[inline(always)]
        pub(crate) fn cos(x: $t) -> $t {
            <$t>::cos(x)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        pub(crate) fn cos(x: $t) -> $t {
            libm::$cos(x)
        }
        #[cfg(feature = "std")]
        #[inline(always)]
        pub(crate) fn atan2(y: $t, x: $t) -> $t {
            <$t>::atan2(y, x)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        pub(crate) fn atan2(y: $t, x: $t) -> $t {
            libm::$atan2(y, x)
        }
        #[cfg(feature = "std")]
        #[inline(always)]
        pub(crate) fn exp(x: $t) -> $t {
            <$t>::exp(x)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        pub(crate) fn exp(x: $t) -> $t {
            libm::$exp(x)
        }
        #[cfg(feature = "std")]
        #[inline(always)]
        pub(crate) fn ln(x: $t) -> $t {
            <$t>::ln(x)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        pub(crate) fn ln(x: $t) -> $t {
            libm::$ln(x)
        }
        #[cfg(feature = "std")]
        #[inline(always)]
        pub(crate) fn abs(x: $t) -> $t {
            <$t>::abs(x)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        pub(crate) fn abs(x: $t) -> $t {
            libm::$abs(x)
        }
        #[cfg(feature = "std")]
        #[inline(always)]
        #[allow(dead_code)] // used for f64 only
        pub(crate) fn hypot(x: $t, y: $t) -> $t {
            <$t>::hypot(x, y)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        #[allow(dead_code)] // used for f64 only
        pub(crate) fn hypot(x: $t, y: $t) -> $t {
            libm::$hypot(x, y)
        }
        #[cfg(feature = "std")]
        #[inline(always)]
        #[allow(dead_code)] // used for f64 only
        pub(crate) fn powf(x: $t, y: $t) -> $t {
            <$t>::powf(x, y)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        #[allow(dead_code)] // used for f64 only
        pub(crate) fn powf(x: $t, y: $t) -> $t {
            libm::$pow(x, y)
        }
        /// Euclidean remainder, `x mod m` in `[0, |m|)`: std's `rem_euclid`, written out
        /// (the same operations) because core lacks it.
        #[inline(always)]
        #[allow(dead_code)] // used for f64 only
        pub(crate) fn rem_euclid(x: $t, m: $t) -> $t {
            let r = x % m;
            if r < 0.0 {
                r + abs(m)
            } else {
                r
            }
        }
    };
}

/// `f64` functions (std or libm, see `float_fns`).
pub(crate) mod f64_fns {
    float_fns!(f64, sqrt, sin, cos, atan2, exp, log, fabs, hypot, pow);
}

/// `f32` functions (std or libm, see `float_fns`).
pub(crate) mod f32_fns {
    float_fns!(f32, sqrtf, sinf, cosf, atan2f, expf, logf, fabsf, hypotf, powf);
}

macro_rules! impl_real_for_float {
    ($t:ty, $m:ident) => {
        impl Real for $t {
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $m::sqrt(self)
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                // std's `sin_cos` is `(sin, cos)`; the same here with either backend.
                ($m::sin(self), $m::cos(self))
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                $m::atan2(self, x)
            }
            #[inline(always)]
            fn exp(self) -> Self {
                $m::exp(self)
            }
            #[inline(always)]
            fn ln(self) -> Self {
                $m::ln(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $m::abs(self)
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
                $m::sin(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                $m::cos(self)
            }
        }
    };
}

impl_real_for_float!(f64, f64_fns);
impl_real_for_float!(f32, f32_fns);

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
}
