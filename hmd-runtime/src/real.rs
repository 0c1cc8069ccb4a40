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
            #[inline(always)]
            fn epsilon() -> f64 {
                <$t>::EPSILON as f64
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

    /// Distance in units in the last place between two finite f64 of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        assert!(a.is_finite() && b.is_finite(), "{a} {b}");
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    fn ulps32(a: f32, b: f32) -> u32 {
        assert!(a.is_finite() && b.is_finite(), "{a} {b}");
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    /// The float functions of the build in use (std's, or libm's without `std`) at points
    /// whose values are core's constants, to 2 ulp: the arguments pi/6, pi/3, pi/4 are
    /// rounded, which moves the true value by up to about 1 ulp, and a value just below
    /// 0.5 counts its (half as large) ulps.
    #[test]
    fn float_functions_at_known_points() {
        use core::f64::consts as c;
        let checks: [(f64, f64); 14] = [
            (Real::sqrt(2.0f64), c::SQRT_2),
            (Real::sqrt(0.25f64), 0.5),
            (Real::sin(c::FRAC_PI_6), 0.5),
            (Real::cos(c::FRAC_PI_3), 0.5),
            (Real::sin_cos(c::FRAC_PI_4).0, c::FRAC_1_SQRT_2),
            (Real::sin_cos(c::FRAC_PI_4).1, c::FRAC_1_SQRT_2),
            (Real::atan2(1.0f64, -1.0), 3.0 * c::FRAC_PI_4),
            (Real::atan2(-1.0f64, 0.0), -c::FRAC_PI_2),
            (Real::exp(1.0f64), c::E),
            (Real::ln(10.0f64), c::LN_10),
            (Real::abs(-3.5f64), 3.5),
            (f64_fns::hypot(3.0, 4.0), 5.0),
            (f64_fns::powf(2.0, 0.5), c::SQRT_2),
            (f64_fns::rem_euclid(-1.0, c::TAU), c::TAU - 1.0),
        ];
        for (i, (got, want)) in checks.into_iter().enumerate() {
            assert!(ulps(got, want) <= 2, "check {i}: {got:e} vs {want:e}");
        }
        assert_eq!(f64_fns::rem_euclid(7.0, 2.0), 1.0);
        assert_eq!(f64_fns::rem_euclid(-7.0, -2.0), 1.0);
        use core::f32::consts as c32;
        let checks32: [(f32, f32); 6] = [
            (Real::sqrt(2.0f32), c32::SQRT_2),
            (Real::sin(c32::FRAC_PI_6), 0.5),
            (Real::cos(c32::FRAC_PI_3), 0.5),
            (Real::atan2(1.0f32, -1.0), 3.0 * c32::FRAC_PI_4),
            (Real::exp(1.0f32), c32::E),
            (Real::ln(10.0f32), c32::LN_10),
        ];
        for (i, (got, want)) in checks32.into_iter().enumerate() {
            assert!(ulps32(got, want) <= 2, "f32 check {i}: {got:e} vs {want:e}");
        }
    }

    /// With `std` on, the build's functions are std's and libm is still linked (nalgebra
    /// needs it): the two agree to 1 ulp over a sample (sqrt exactly, both are correctly
    /// rounded), which is the difference the crate documents between its two builds.
    #[cfg(feature = "std")]
    #[test]
    fn std_and_libm_agree_to_one_ulp() {
        let mut rng = hmd_test_kit::Rng::new(7);
        let mut worst = [0u64; 7];
        for _ in 0..20_000 {
            let x = rng.uniform(-50.0, 50.0);
            let y = rng.uniform(-50.0, 50.0);
            let p = rng.uniform(1e-6, 1e6);
            let e = rng.uniform(-700.0, 700.0);
            let pairs = [
                (f64::sqrt(p), libm::sqrt(p)),
                (f64::sin(x), libm::sin(x)),
                (f64::cos(x), libm::cos(x)),
                (f64::atan2(y, x), libm::atan2(y, x)),
                (f64::exp(e), libm::exp(e)),
                (f64::ln(p), libm::log(p)),
                (f64::hypot(x, y), libm::hypot(x, y)),
            ];
            for (w, (a, b)) in worst.iter_mut().zip(pairs) {
                *w = (*w).max(ulps(a, b));
            }
            let (x32, p32) = (x as f32, p as f32);
            assert!(ulps32(f32::sin(x32), libm::sinf(x32)) <= 1, "sinf({x32})");
            assert!(ulps32(f32::cos(x32), libm::cosf(x32)) <= 1, "cosf({x32})");
            assert!(
                ulps32(f32::sqrt(p32), libm::sqrtf(p32)) == 0,
                "sqrtf({p32})"
            );
        }
        std::eprintln!("std vs libm, largest ulp difference [sqrt, sin, cos, atan2, exp, ln, hypot]: {worst:?}");
        assert_eq!(worst[0], 0, "sqrt differs: {worst:?}");
        assert!(
            worst.iter().all(|&w| w <= 1),
            "[sqrt, sin, cos, atan2, exp, ln, hypot]: {worst:?} ulp"
        );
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
