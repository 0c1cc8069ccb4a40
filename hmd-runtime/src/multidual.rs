//! Multidual numbers: truncated Taylor series `sum_k c[k] eps^k`, `eps^K = 0`.

use crate::Real;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A multidual number of order `K - 1`: `x = sum_{k<K} c[k] eps^k` with `eps^K = 0` (Eq. 7).
///
/// `c[k]` is a Taylor coefficient: the k-th time derivative divided by k! (Eq. 13, 38).
/// `K` is the number of coefficients, so `Multidual<f64, 4>` has order 3 (up to jerk).
/// Every function is evaluated by a Theta(K^2) recurrence on the coefficients.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Multidual<T, const K: usize> {
    /// Taylor coefficients, `c[0]` is the real part.
    pub c: [T; K],
}

/// `1 / k` as a constant of the domain.
#[inline(always)]
fn inv<T: Real>(k: usize) -> T {
    T::from_f64(1.0 / k as f64)
}

/// `k` as a constant of the domain.
#[inline(always)]
fn num<T: Real>(k: usize) -> T {
    T::from_f64(k as f64)
}

impl<T: Real, const K: usize> Multidual<T, K> {
    /// The order n = K - 1 (the highest derivative carried).
    pub const ORDER: usize = K - 1;

    /// Compile-time check, evaluated where a function reads `c[0]`: `K >= 1`.
    pub(crate) const NONEMPTY: () = assert!(K >= 1, "multidual numbers need K >= 1 coefficients");

    /// The constant `x` (all higher coefficients zero).
    #[inline]
    pub fn constant(x: T) -> Self {
        let () = Self::NONEMPTY;
        let mut c = [T::zero(); K];
        c[0] = x;
        Self { c }
    }

    /// Zero.
    #[inline]
    pub fn zero() -> Self {
        Self { c: [T::zero(); K] }
    }

    /// One.
    #[inline]
    pub fn one() -> Self {
        Self::constant(T::one())
    }

    /// From Taylor coefficients (`c[k]` = k-th derivative / k!).
    #[inline]
    pub fn from_coefficients(c: [T; K]) -> Self {
        Self { c }
    }

    /// From time derivatives `x, x', x'', ...` (scales entry k by 1/k!).
    pub fn from_derivatives(d: [T; K]) -> Self {
        let mut c = d;
        let mut f = 1.0;
        for (k, ck) in c.iter_mut().enumerate().skip(1) {
            f /= k as f64;
            *ck *= T::from_f64(f);
        }
        Self { c }
    }

    /// The time derivatives `x, x', x'', ...` (entry k times k!).
    pub fn derivatives(&self) -> [T; K] {
        let mut d = self.c;
        let mut f = 1.0;
        for (k, dk) in d.iter_mut().enumerate().skip(1) {
            f *= k as f64;
            *dk *= T::from_f64(f);
        }
        d
    }

    /// The time variable `t0 + eps`, seed of automatic differentiation (Eq. 13).
    pub fn variable(t0: T) -> Self {
        let mut x = Self::constant(t0);
        if K > 1 {
            x.c[1] = T::one();
        }
        x
    }

    /// The real part `c[0]`.
    #[inline]
    pub fn real(&self) -> T {
        let () = Self::NONEMPTY;
        self.c[0]
    }

    /// Multiplication by a scalar.
    #[inline]
    pub fn scale(&self, s: T) -> Self {
        let mut c = self.c;
        for ck in c.iter_mut() {
            *ck *= s;
        }
        Self { c }
    }

    /// Truncated product (Cauchy convolution).
    #[inline]
    pub fn mul_md(&self, b: &Self) -> Self {
        let mut c = [T::zero(); K];
        for (k, ck) in c.iter_mut().enumerate() {
            let mut s = self.c[0] * b.c[k];
            for i in 1..=k {
                s += self.c[i] * b.c[k - i];
            }
            *ck = s;
        }
        Self { c }
    }

    /// Truncated square: the convolution's symmetric terms taken once and doubled,
    /// `c_k = 2 sum_{i < k-i} a_i a_{k-i} + a_{k/2}^2` (about half the products of
    /// `self.mul_md(self)`).
    #[inline]
    pub fn square(&self) -> Self {
        let mut c = [T::zero(); K];
        for (k, ck) in c.iter_mut().enumerate() {
            let mut s = T::zero();
            for i in 0..k.div_ceil(2) {
                s += self.c[i] * self.c[k - i];
            }
            s += s;
            if k % 2 == 0 {
                s += self.c[k / 2] * self.c[k / 2];
            }
            *ck = s;
        }
        Self { c }
    }

    /// Quotient `self / b`: `q_k = (a_k - sum_{i=1..k} b_i q_{k-i}) / b_0`.
    pub fn div_md(&self, b: &Self) -> Self {
        let () = Self::NONEMPTY;
        let r = T::one() / b.c[0];
        let mut q = [T::zero(); K];
        for k in 0..K {
            let mut s = self.c[k];
            for i in 1..=k {
                s -= b.c[i] * q[k - i];
            }
            q[k] = s * r;
        }
        Self { c: q }
    }

    /// Reciprocal `1 / self`.
    pub fn recip(&self) -> Self {
        Self::one().div_md(self)
    }

    /// Square root: `s_k = (a_k - sum_{i=1..k-1} s_i s_{k-i}) / (2 s_0)`.
    pub fn sqrt(&self) -> Self {
        let () = Self::NONEMPTY;
        let mut s = [T::zero(); K];
        s[0] = self.c[0].sqrt();
        if K > 1 {
            let r = T::one() / (s[0] + s[0]);
            for k in 1..K {
                let mut acc = self.c[k];
                for i in 1..k {
                    acc -= s[i] * s[k - i];
                }
                s[k] = acc * r;
            }
        }
        Self { c: s }
    }

    /// Sine and cosine together: `k s_k = sum j a_j c_{k-j}`, `k c_k = -sum j a_j s_{k-j}`.
    pub fn sin_cos(&self) -> (Self, Self) {
        let () = Self::NONEMPTY;
        let mut s = [T::zero(); K];
        let mut c = [T::zero(); K];
        let (s0, c0) = self.c[0].sin_cos();
        s[0] = s0;
        c[0] = c0;
        for k in 1..K {
            let mut ss = T::zero();
            let mut cc = T::zero();
            for j in 1..=k {
                let ja = self.c[j] * num::<T>(j);
                ss += ja * c[k - j];
                cc += ja * s[k - j];
            }
            let r = inv::<T>(k);
            s[k] = ss * r;
            c[k] = -(cc * r);
        }
        (Self { c: s }, Self { c })
    }

    /// Sine (Eq. 9).
    pub fn sin(&self) -> Self {
        self.sin_cos().0
    }

    /// Cosine (Eq. 10).
    pub fn cos(&self) -> Self {
        self.sin_cos().1
    }

    /// Exponential: `k e_k = sum_{j=1..k} j a_j e_{k-j}`.
    pub fn exp(&self) -> Self {
        let () = Self::NONEMPTY;
        let mut e = [T::zero(); K];
        e[0] = self.c[0].exp();
        for k in 1..K {
            let mut acc = T::zero();
            for j in 1..=k {
                acc += self.c[j] * num::<T>(j) * e[k - j];
            }
            e[k] = acc * inv::<T>(k);
        }
        Self { c: e }
    }

    /// Natural logarithm: `l_k = (a_k - (1/k) sum_{j=1..k-1} j l_j a_{k-j}) / a_0`.
    pub fn ln(&self) -> Self {
        let () = Self::NONEMPTY;
        let mut l = [T::zero(); K];
        l[0] = self.c[0].ln();
        if K > 1 {
            let r = T::one() / self.c[0];
            for k in 1..K {
                let mut acc = T::zero();
                for (j, lj) in l.iter().enumerate().take(k).skip(1) {
                    acc += *lj * num::<T>(j) * self.c[k - j];
                }
                l[k] = (self.c[k] - acc * inv::<T>(k)) * r;
            }
        }
        Self { c: l }
    }

    /// Four-quadrant arctangent of `self / x` (Eq. 11).
    ///
    /// The real part is `atan2(y_0, x_0)`; the rest integrates
    /// `theta' = (x y' - y x') / (x^2 + y^2)`, so it is smooth wherever
    /// `x_0^2 + y_0^2 != 0`, including `x_0 = 0`.
    pub fn atan2(&self, x: &Self) -> Self {
        let norm = x.square() + self.square();
        self.atan2_with_norm(x, &norm)
    }

    /// [`Multidual::atan2`] given `norm = x^2 + y^2`, which the HMD atan2 shares with its
    /// dual part (Eq. 12).
    pub(crate) fn atan2_with_norm(&self, x: &Self, norm: &Self) -> Self {
        let () = Self::NONEMPTY;
        let y = self;
        let d = &norm.c;
        let mut th = [T::zero(); K];
        th[0] = y.c[0].atan2(x.c[0]);
        if K > 1 {
            // Series of length K - 1: numerator N = x y' - y x'; q = N / (x^2 + y^2),
            // then theta_k = q_{k-1} / k.
            let r = T::one() / d[0];
            let mut q = [T::zero(); K];
            for k in 0..K - 1 {
                // N_k = sum_{i+j=k+1} j (x_i y_j - y_i x_j): the terms (i, j) and (j, i)
                // pair to (j - i)(x_i y_j - x_j y_i), and i = j cancels.
                let mut s = T::zero();
                for i in 0..(k + 1).div_ceil(2) {
                    let j = k + 1 - i;
                    let det = x.c[i] * y.c[j] - x.c[j] * y.c[i];
                    s += if j - i == 1 {
                        det
                    } else {
                        det * num::<T>(j - i)
                    };
                }
                for i in 1..=k {
                    s -= d[i] * q[k - i];
                }
                q[k] = s * r;
                th[k + 1] = q[k] * inv::<T>(k + 1);
            }
        }
        Self { c: th }
    }

    /// `sqrt(1 - x^2)` and the arcsine series together: `theta' = x' / sqrt(1 - x^2)`,
    /// integrated by the quotient recurrence (Theta(K^2)); the real part of `1 - x^2` is
    /// formed as `(1 - x0)(1 + x0)` for accuracy near `|x0| = 1`.
    pub(crate) fn asin_series(&self) -> (Self, Self) {
        let () = Self::NONEMPTY;
        let x = self;
        let one = T::one();
        let mut w = (x.mul_md(x)).scale(-one);
        w.c[0] = (one - x.c[0]) * (one + x.c[0]);
        let s = w.sqrt();
        let mut th = [T::zero(); K];
        th[0] = x.c[0].atan2(s.c[0]);
        if K > 1 {
            // q = x' / s (series of length K - 1), theta_{k+1} = q_k / (k + 1).
            let r = one / s.c[0];
            let mut q = [T::zero(); K];
            for k in 0..K - 1 {
                let mut acc = x.c[k + 1] * num::<T>(k + 1);
                for i in 1..=k {
                    acc -= s.c[i] * q[k - i];
                }
                q[k] = acc * r;
                th[k + 1] = q[k] * inv::<T>(k + 1);
            }
        }
        (Self { c: th }, s)
    }

    /// Arcsine, for `|x0| < 1` (at `|x0| = 1` the higher coefficients are not finite,
    /// outside the domain nothing is): `theta' = x' / sqrt(1 - x^2)`.
    pub fn asin(&self) -> Self {
        self.asin_series().0
    }

    /// Arccosine, for `|x0| < 1`: `theta' = -x' / sqrt(1 - x^2)`, the real part
    /// `atan2(sqrt(1 - x0^2), x0)` (accurate near `x0 = 1` too).
    pub fn acos(&self) -> Self {
        let (a, s) = self.asin_series();
        let mut c = -a;
        c.c[0] = s.c[0].atan2(self.c[0]);
        c
    }

    /// Arctangent, `atan2(self, 1)`.
    pub fn atan(&self) -> Self {
        self.atan2(&Self::one())
    }

    /// Integer power by repeated squaring (correct also where `c[0] = 0`).
    pub fn powi(&self, n: i32) -> Self {
        let mut base = *self;
        let mut acc = Self::one();
        let mut e = n.unsigned_abs();
        while e > 0 {
            if e & 1 == 1 {
                acc = acc.mul_md(&base);
            }
            e >>= 1;
            if e > 0 {
                base = base.mul_md(&base);
            }
        }
        if n < 0 {
            acc.recip()
        } else {
            acc
        }
    }
}

impl<T: Real, const K: usize> Add for Multidual<T, K> {
    type Output = Self;
    #[inline]
    fn add(self, b: Self) -> Self {
        let mut c = self.c;
        for (ck, bk) in c.iter_mut().zip(b.c) {
            *ck += bk;
        }
        Self { c }
    }
}

impl<T: Real, const K: usize> Sub for Multidual<T, K> {
    type Output = Self;
    #[inline]
    fn sub(self, b: Self) -> Self {
        let mut c = self.c;
        for (ck, bk) in c.iter_mut().zip(b.c) {
            *ck -= bk;
        }
        Self { c }
    }
}

impl<T: Real, const K: usize> Neg for Multidual<T, K> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        let mut c = self.c;
        for ck in c.iter_mut() {
            *ck = -*ck;
        }
        Self { c }
    }
}

impl<T: Real, const K: usize> Mul for Multidual<T, K> {
    type Output = Self;
    #[inline]
    fn mul(self, b: Self) -> Self {
        self.mul_md(&b)
    }
}

impl<T: Real, const K: usize> Div for Multidual<T, K> {
    type Output = Self;
    #[inline]
    fn div(self, b: Self) -> Self {
        self.div_md(&b)
    }
}

impl<T: Real, const K: usize> Mul<T> for Multidual<T, K> {
    type Output = Self;
    #[inline]
    fn mul(self, s: T) -> Self {
        self.scale(s)
    }
}

macro_rules! assign_ops {
    ($ty:ident) => {
        impl<T: Real, const K: usize> AddAssign for $ty<T, K> {
            #[inline]
            fn add_assign(&mut self, b: Self) {
                *self = *self + b;
            }
        }
        impl<T: Real, const K: usize> SubAssign for $ty<T, K> {
            #[inline]
            fn sub_assign(&mut self, b: Self) {
                *self = *self - b;
            }
        }
        impl<T: Real, const K: usize> MulAssign for $ty<T, K> {
            #[inline]
            fn mul_assign(&mut self, b: Self) {
                *self = *self * b;
            }
        }
        impl<T: Real, const K: usize> DivAssign for $ty<T, K> {
            #[inline]
            fn div_assign(&mut self, b: Self) {
                *self = *self / b;
            }
        }
    };
}
pub(crate) use assign_ops;
assign_ops!(Multidual);
