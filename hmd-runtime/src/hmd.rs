//! Hyper-multidual numbers: dual numbers over multidual numbers (Section 3.1).

use crate::multidual::{assign_ops, Multidual};
use crate::Real;
use core::fmt;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A hyper-multidual (HMD) number `x = re + eps0 du` with multidual `re`, `du` (Eq. 7).
///
/// Flat layout (`#[repr(C)]`): `[re.c[0..K], du.c[0..K]]`, 2K scalars. For a joint,
/// `re` is the rotation angle alpha(t) and `du` the translation d(t) along the joint line
/// (Eq. 18), each as Taylor coefficients. A function extends by
/// `f(A + eps0 B) = f(A) + eps0 B f'(A)` (Eq. 8).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hmd<T, const K: usize> {
    /// The real (non-dual) multidual part.
    pub re: Multidual<T, K>,
    /// The dual part, the coefficient of eps0.
    pub du: Multidual<T, K>,
}

impl<T: Real, const K: usize> Hmd<T, K> {
    /// The order n = K - 1.
    pub const ORDER: usize = K - 1;

    /// From the two multidual parts.
    #[inline]
    pub fn new(re: Multidual<T, K>, du: Multidual<T, K>) -> Self {
        Self { re, du }
    }

    /// The real constant `x`.
    #[inline]
    pub fn constant(x: T) -> Self {
        Self::new(Multidual::constant(x), Multidual::zero())
    }

    /// The dual constant `re + eps0 du` (no eps terms).
    #[inline]
    pub fn from_dual(re: T, du: T) -> Self {
        Self::new(Multidual::constant(re), Multidual::constant(du))
    }

    /// Zero.
    #[inline]
    pub fn zero() -> Self {
        Self::new(Multidual::zero(), Multidual::zero())
    }

    /// One.
    #[inline]
    pub fn one() -> Self {
        Self::constant(T::one())
    }

    /// From Taylor coefficients of both parts.
    #[inline]
    pub fn from_coefficients(re: [T; K], du: [T; K]) -> Self {
        Self::new(
            Multidual::from_coefficients(re),
            Multidual::from_coefficients(du),
        )
    }

    /// From time derivatives of both parts (`alpha, alpha', ...` and `d, d', ...`).
    pub fn from_derivatives(re: [T; K], du: [T; K]) -> Self {
        Self::new(
            Multidual::from_derivatives(re),
            Multidual::from_derivatives(du),
        )
    }

    /// Time derivatives of both parts, as Table 1 prints them.
    pub fn derivatives(&self) -> ([T; K], [T; K]) {
        (self.re.derivatives(), self.du.derivatives())
    }

    /// The time variable `t0 + eps` (dual part zero).
    pub fn variable(t0: T) -> Self {
        Self::new(Multidual::variable(t0), Multidual::zero())
    }

    /// Multiplication by a real scalar.
    #[inline]
    pub fn scale(&self, s: T) -> Self {
        Self::new(self.re.scale(s), self.du.scale(s))
    }

    /// Multiplication by the dual constant `re + eps0 du`: Theta(K), not Theta(K^2).
    #[inline]
    pub fn mul_dual(&self, re: T, du: T) -> Self {
        let mut d = self.du.scale(re);
        for (dk, rk) in d.c.iter_mut().zip(self.re.c) {
            *dk += rk * du;
        }
        Self::new(self.re.scale(re), d)
    }

    /// Product: `(A1 + eps0 B1)(A2 + eps0 B2) = A1 A2 + eps0 (A1 B2 + B1 A2)`.
    #[inline]
    pub fn mul_hmd(&self, b: &Self) -> Self {
        Self::new(
            self.re.mul_md(&b.re),
            self.re.mul_md(&b.du) + self.du.mul_md(&b.re),
        )
    }

    /// Square: `A^2 + eps0 2 A B` ([`Multidual::square`] for `A^2`).
    #[inline]
    pub fn square(&self) -> Self {
        let p = self.re.mul_md(&self.du);
        Self::new(self.re.square(), p + p)
    }

    /// Quotient: `Q + eps0 (B - Q D) / C` with `Q = A / C`.
    pub fn div_hmd(&self, b: &Self) -> Self {
        let q = self.re.div_md(&b.re);
        let d = (self.du - q.mul_md(&b.du)).div_md(&b.re);
        Self::new(q, d)
    }

    /// Reciprocal.
    pub fn recip(&self) -> Self {
        Self::one().div_hmd(self)
    }

    /// Square root: `sqrt(A) + eps0 B / (2 sqrt(A))`.
    pub fn sqrt(&self) -> Self {
        let s = self.re.sqrt();
        let d = self.du.div_md(&(s + s));
        Self::new(s, d)
    }

    /// Sine and cosine together (Eq. 9, 10).
    pub fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (
            Self::new(s, self.du.mul_md(&c)),
            Self::new(c, -self.du.mul_md(&s)),
        )
    }

    /// Sine (Eq. 9).
    pub fn sin(&self) -> Self {
        self.sin_cos().0
    }

    /// Cosine (Eq. 10).
    pub fn cos(&self) -> Self {
        self.sin_cos().1
    }

    /// Four-quadrant arctangent of `self / x` (Eq. 11-12): smooth wherever
    /// `Re(x)^2 + Re(self)^2 != 0`, also at `Re(x) = 0`.
    pub fn atan2(&self, x: &Self) -> Self {
        self.atan2_with_norm(x, &(x.re.square() + self.re.square()))
    }

    /// [`Hmd::atan2`] given `norm = Re(x)^2 + Re(self)^2`, where an identity of the
    /// caller's gives it more cheaply (Eq. 12: the real part's series and the dual part
    /// share it).
    pub(crate) fn atan2_with_norm(&self, x: &Self, norm: &Multidual<T, K>) -> Self {
        let y = self;
        let th = y.re.atan2_with_norm(&x.re, norm);
        let num = x.re.mul_md(&y.du) - y.re.mul_md(&x.du);
        Self::new(th, num.div_md(norm))
    }

    /// Arcsine: `asin(A) + eps0 B / sqrt(1 - A^2)`, for `|Re A| < 1`.
    pub fn asin(&self) -> Self {
        let (a, s) = self.re.asin_series();
        Self::new(a, self.du.div_md(&s))
    }

    /// Arccosine: `acos(A) - eps0 B / sqrt(1 - A^2)`, for `|Re A| < 1`.
    pub fn acos(&self) -> Self {
        let (a, s) = self.re.asin_series();
        let mut c = -a;
        c.c[0] = s.c[0].atan2(self.re.c[0]);
        Self::new(c, -self.du.div_md(&s))
    }

    /// Arctangent.
    pub fn atan(&self) -> Self {
        self.atan2(&Self::one())
    }

    /// Exponential: `exp(A) (1 + eps0 B)`.
    pub fn exp(&self) -> Self {
        let e = self.re.exp();
        Self::new(e, self.du.mul_md(&e))
    }

    /// Natural logarithm: `ln(A) + eps0 B / A`.
    pub fn ln(&self) -> Self {
        Self::new(self.re.ln(), self.du.div_md(&self.re))
    }

    /// Integer power: `A^n + eps0 n A^(n-1) B`.
    pub fn powi(&self, n: i32) -> Self {
        if n == 0 {
            return Self::one();
        }
        // A^(n-1), then A^n = A^(n-1) A; for n < 0 from A^n (n - 1 may overflow i32).
        let (p1, p) = if n > 0 {
            let p1 = self.re.powi(n - 1);
            (p1, p1.mul_md(&self.re))
        } else {
            let p = self.re.powi(n);
            (p.div_md(&self.re), p)
        };
        Self::new(p, p1.mul_md(&self.du).scale(T::from_f64(n as f64)))
    }

    /// The scalar part `Re(re.c[0])`, the value at the instant, no dual part.
    #[inline]
    pub fn real(&self) -> T {
        let () = Multidual::<T, K>::NONEMPTY;
        self.re.c[0]
    }
}

impl<T: Real, const K: usize> Add for Hmd<T, K> {
    type Output = Self;
    #[inline]
    fn add(self, b: Self) -> Self {
        Self::new(self.re + b.re, self.du + b.du)
    }
}

impl<T: Real, const K: usize> Sub for Hmd<T, K> {
    type Output = Self;
    #[inline]
    fn sub(self, b: Self) -> Self {
        Self::new(self.re - b.re, self.du - b.du)
    }
}

impl<T: Real, const K: usize> Neg for Hmd<T, K> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.re, -self.du)
    }
}

impl<T: Real, const K: usize> Mul for Hmd<T, K> {
    type Output = Self;
    #[inline]
    fn mul(self, b: Self) -> Self {
        self.mul_hmd(&b)
    }
}

impl<T: Real, const K: usize> Div for Hmd<T, K> {
    type Output = Self;
    #[inline]
    fn div(self, b: Self) -> Self {
        self.div_hmd(&b)
    }
}

impl<T: Real, const K: usize> Mul<T> for Hmd<T, K> {
    type Output = Self;
    #[inline]
    fn mul(self, s: T) -> Self {
        self.scale(s)
    }
}

impl<const K: usize> Mul<Hmd<f64, K>> for f64 {
    type Output = Hmd<f64, K>;
    #[inline]
    fn mul(self, h: Hmd<f64, K>) -> Hmd<f64, K> {
        h.scale(self)
    }
}

assign_ops!(Hmd);

/// A stack buffer for one formatted coefficient (no allocation): `{:.9}` of any finite
/// `f64` is at most 1 + 309 + 1 + 9 = 320 bytes; `inf` and `NaN` are shorter.
struct CoefficientText {
    bytes: [u8; 328],
    len: usize,
}

impl fmt::Write for CoefficientText {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        let dst = self.bytes.get_mut(self.len..end).ok_or(fmt::Error)?;
        dst.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl CoefficientText {
    /// The text written so far (whole `str`s only, so always UTF-8).
    fn as_str(&self) -> &str {
        core::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

/// A coefficient in the paper's print style: 9 decimals, trailing zeros dropped, `-0`
/// printed as `0`; from 1e10 on in magnitude, 10 significant digits with an exponent
/// (`1.5e200`, not 201 digits). Calls `with` on the text (kept on the stack).
fn with_coefficient<R>(x: f64, with: impl FnOnce(&str) -> R) -> Result<R, fmt::Error> {
    let mut text = CoefficientText {
        bytes: [0; 328],
        len: 0,
    };
    let large = x.is_finite() && x.abs() >= 1e10;
    if large {
        fmt::write(&mut text, format_args!("{:.9e}", x))?;
    } else {
        fmt::write(&mut text, format_args!("{:.9}", x))?;
    }
    let s = text.as_str();
    if large {
        // `1.500000000e200`: the mantissa's trailing zeros dropped, the exponent kept.
        let (mantissa, exponent) = s.split_at(s.find('e').unwrap_or(s.len()));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        let mut short = CoefficientText {
            bytes: [0; 328],
            len: 0,
        };
        fmt::write(&mut short, format_args!("{mantissa}{exponent}"))?;
        return Ok(with(short.as_str()));
    }
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    };
    Ok(with(if s == "-0" { "0" } else { s }))
}

/// Whether every coefficient prints as `0` (the series prints nothing).
fn series_is_zero(c: &[f64]) -> Result<bool, fmt::Error> {
    for &x in c {
        if !with_coefficient(x, |v| v == "0")? {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Writes a multidual number in the paper's print style: `3.141592654 + 6*eps - 1*eps^2`
/// (nothing for a series whose coefficients all print as `0`).
fn write_series(c: &[f64], f: &mut fmt::Formatter<'_>) -> fmt::Result {
    let mut first = true;
    for (k, &x) in c.iter().enumerate() {
        with_coefficient(x, |v| {
            if v == "0" {
                return Ok(());
            }
            let (neg, mag) = match v.strip_prefix('-') {
                Some(m) => (true, m),
                None => (false, v),
            };
            if first {
                if neg {
                    f.write_str("-")?;
                }
            } else {
                f.write_str(if neg { " - " } else { " + " })?;
            }
            first = false;
            match k {
                0 => f.write_str(mag),
                1 => write!(f, "{mag}*eps"),
                _ => write!(f, "{mag}*eps^{k}"),
            }
        })??;
    }
    Ok(())
}

/// Formats as the paper prints (Fig. 1, 2): `(3.141592654 + 6*eps) + eps0*(-1 - 12*eps)`.
fn paper_style(re: &[f64], du: &[f64], f: &mut fmt::Formatter<'_>) -> fmt::Result {
    match (series_is_zero(re)?, series_is_zero(du)?) {
        (true, true) => f.write_str("0"),
        (false, true) => write_series(re, f),
        (true, false) => {
            f.write_str("eps0*(")?;
            write_series(du, f)?;
            f.write_str(")")
        }
        (false, false) => {
            f.write_str("(")?;
            write_series(re, f)?;
            f.write_str(") + eps0*(")?;
            write_series(du, f)?;
            f.write_str(")")
        }
    }
}

impl<const K: usize> fmt::Display for Hmd<f64, K> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        paper_style(&self.re.c, &self.du.c, f)
    }
}

impl<const K: usize> fmt::Display for Hmd<f32, K> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let re = self.re.c.map(f64::from);
        let du = self.du.c.map(f64::from);
        paper_style(&re, &du, f)
    }
}

impl<const K: usize> fmt::Display for Multidual<f64, K> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if series_is_zero(&self.c)? {
            f.write_str("0")
        } else {
            write_series(&self.c, f)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;

    #[test]
    fn prints_like_the_paper() {
        let a = Hmd::<f64, 4>::from_coefficients(
            [core::f64::consts::PI, 6.0, -1.0, -3.0],
            [-1.0, -12.0, 4.828427125, 54.0],
        );
        assert_eq!(
            a.to_string(),
            "(3.141592654 + 6*eps - 1*eps^2 - 3*eps^3) + eps0*(-1 - 12*eps + 4.828427125*eps^2 + 54*eps^3)"
        );
        let b = Hmd::<f64, 4>::from_coefficients([0.0; 4], [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(b.to_string(), "eps0*(1)");
        assert_eq!(Hmd::<f64, 2>::zero().to_string(), "0");
        assert_eq!(Hmd::<f64, 3>::constant(1.0).to_string(), "1");
        let c = Hmd::<f64, 3>::from_coefficients([0.0, 0.0, -1.0], [0.0; 3]);
        assert_eq!(c.to_string(), "-1*eps^2");
        // Large magnitudes with an exponent (they printed every digit before the point).
        let d = Hmd::<f64, 3>::from_coefficients([1.5e200, -2.0e10, 9999999999.0], [0.0; 3]);
        assert_eq!(d.to_string(), "1.5e200 - 2e10*eps + 9999999999*eps^2");
        let e = Hmd::<f64, 2>::from_coefficients([f64::MAX, -1.0 / 3.0 * 1e12], [0.0; 2]);
        assert_eq!(e.to_string(), "1.797693135e308 - 3.333333333e11*eps");
    }
}
