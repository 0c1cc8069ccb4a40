//! A double-double scalar (`hi + lo`, about 106 bits, relative rounding ~1e-32) that
//! implements [`Real`], so the same generic `inverse_raw` runs in higher precision and
//! gives the reference of the status sweep. Test helper only: written for accuracy, not
//! speed (error-free transformations with `mul_add`, series for sin/cos/exp, one Newton
//! step for atan2 and ln).
#![allow(dead_code)]

use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use hmd_runtime::{DualTensor, Hmd, Real};

/// `hi + lo` with `|lo| <= ulp(hi) / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dd {
    /// Leading part.
    pub hi: f64,
    /// Trailing part.
    pub lo: f64,
}

const PI_2: Dd = Dd {
    hi: core::f64::consts::FRAC_PI_2,
    lo: 6.123_233_995_736_766e-17,
};
const LN_2: Dd = Dd {
    hi: core::f64::consts::LN_2,
    lo: 2.319_046_813_846_299_6e-17,
};

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    /// The double `x`.
    pub const fn new(x: f64) -> Self {
        Dd { hi: x, lo: 0.0 }
    }

    /// Rounded to the nearest double.
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    fn renorm(hi: f64, lo: f64) -> Self {
        let (hi, lo) = quick_two_sum(hi, lo);
        Dd { hi, lo }
    }

    fn mul_f64(self, b: f64) -> Self {
        let (p, e) = two_prod(self.hi, b);
        Dd::renorm(p, e + self.lo * b)
    }

    fn ldexp(self, k: i32) -> Self {
        let f = 2f64.powi(k);
        Dd {
            hi: self.hi * f,
            lo: self.lo * f,
        }
    }

    fn round(self) -> f64 {
        let r = self.hi.round();
        if r == self.hi {
            // hi is an integer; lo may move it across the half.
            r + self.lo.round()
        } else {
            r
        }
    }

    /// sin and cos of `|r| <= pi/4` by their Taylor series.
    fn sin_cos_small(r: Dd) -> (Dd, Dd) {
        let r2 = r * r;
        let (mut s, mut c) = (r, Dd::new(1.0));
        let (mut ts, mut tc) = (r, Dd::new(1.0));
        let mut k = 1.0;
        loop {
            ts = -(ts * r2) / Dd::new((k + 1.0) * (k + 2.0));
            tc = -(tc * r2) / Dd::new(k * (k + 1.0));
            s += ts;
            c += tc;
            k += 2.0;
            if tc.hi.abs() < 1e-36 && ts.hi.abs() < 1e-36 || k > 60.0 {
                return (s, c);
            }
        }
    }
}

impl Add for Dd {
    type Output = Dd;
    fn add(self, b: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, b.hi);
        let (t, f) = two_sum(self.lo, b.lo);
        let (s, e) = quick_two_sum(s, e + t);
        Dd::renorm(s, e + f)
    }
}

impl Neg for Dd {
    type Output = Dd;
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Dd {
    type Output = Dd;
    fn sub(self, b: Dd) -> Dd {
        self + (-b)
    }
}

impl Mul for Dd {
    type Output = Dd;
    fn mul(self, b: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, b.hi);
        Dd::renorm(p, e + (self.hi * b.lo + self.lo * b.hi))
    }
}

impl Div for Dd {
    type Output = Dd;
    fn div(self, b: Dd) -> Dd {
        let q1 = self.hi / b.hi;
        let r = self - b.mul_f64(q1);
        let q2 = r.hi / b.hi;
        let r = r - b.mul_f64(q2);
        let q3 = r.hi / b.hi;
        let (q1, q2) = quick_two_sum(q1, q2);
        Dd { hi: q1, lo: q2 } + Dd::new(q3)
    }
}

macro_rules! assign {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Dd {
            fn $f(&mut self, b: Dd) {
                *self = *self $op b;
            }
        }
    };
}
assign!(AddAssign, add_assign, +);
assign!(SubAssign, sub_assign, -);
assign!(MulAssign, mul_assign, *);
assign!(DivAssign, div_assign, /);

impl PartialOrd for Dd {
    fn partial_cmp(&self, b: &Dd) -> Option<core::cmp::Ordering> {
        match self.hi.partial_cmp(&b.hi) {
            Some(core::cmp::Ordering::Equal) => self.lo.partial_cmp(&b.lo),
            o => o,
        }
    }
}

impl Real for Dd {
    fn from_f64(x: f64) -> Self {
        Dd::new(x)
    }
    fn sqrt(self) -> Self {
        if self.hi <= 0.0 {
            return Dd::new(self.hi.sqrt());
        }
        let x = self.hi.sqrt();
        let xx = Dd::new(x);
        xx + (self - xx * xx) / Dd::new(2.0 * x)
    }
    fn sin_cos(self) -> (Self, Self) {
        if !self.hi.is_finite() {
            return (Dd::new(f64::NAN), Dd::new(f64::NAN));
        }
        let k = (self / PI_2).round();
        let r = self - PI_2.mul_f64(k);
        let (s, c) = Dd::sin_cos_small(r);
        match (k as i64).rem_euclid(4) {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }
    fn atan2(self, x: Self) -> Self {
        let z = self.hi.atan2(x.hi);
        if (self.hi == 0.0 && x.hi == 0.0) || !z.is_finite() {
            return Dd::new(z);
        }
        let mut z = Dd::new(z);
        for _ in 0..2 {
            let (s, c) = z.sin_cos();
            z += (self * c - x * s) / (x * c + self * s);
        }
        z
    }
    fn exp(self) -> Self {
        if !self.hi.is_finite() || self.hi.abs() > 700.0 {
            return Dd::new(self.hi.exp());
        }
        let k = (self / LN_2).round();
        let r = (self - LN_2.mul_f64(k)).ldexp(-8);
        let (mut sum, mut term) = (Dd::new(0.0), Dd::new(1.0));
        let mut i = 1.0;
        while term.hi.abs() > 1e-36 && i < 40.0 {
            term = term * r / Dd::new(i);
            sum += term;
            i += 1.0;
        }
        // exp(r) - 1 = sum; square 8 times: (1 + s)^2 - 1 = 2 s + s^2.
        for _ in 0..8 {
            sum = sum + sum + sum * sum;
        }
        (sum + Dd::new(1.0)).ldexp(k as i32)
    }
    fn ln(self) -> Self {
        if self.hi <= 0.0 || !self.hi.is_finite() {
            return Dd::new(self.hi.ln());
        }
        let mut x = Dd::new(self.hi.ln());
        for _ in 0..2 {
            x = x + self * (-x).exp() - Dd::new(1.0);
        }
        x
    }
    fn abs(self) -> Self {
        if self.hi < 0.0 {
            -self
        } else {
            self
        }
    }
    fn max(self, other: Self) -> Self {
        if self.hi.is_nan() || self < other {
            other
        } else {
            self
        }
    }
    fn min(self, other: Self) -> Self {
        if self.hi.is_nan() || other < self {
            other
        } else {
            self
        }
    }
    fn lt_flag(self, other: Self) -> Self {
        Dd::new((self < other) as u8 as f64)
    }
    fn le_flag(self, other: Self) -> Self {
        Dd::new((self <= other) as u8 as f64)
    }
    fn finite_flag(self) -> Self {
        Dd::new((self.hi.is_finite() && self.lo.is_finite()) as u8 as f64)
    }
    fn select(self, if_true: Self, if_false: Self) -> Self {
        if self.hi != 0.0 {
            if_true
        } else {
            if_false
        }
    }
}

/// A dual tensor's coefficients in double-double (exactly: every f64 is one).
pub fn dd_tensor<const K: usize>(t: &DualTensor<f64, K>) -> DualTensor<Dd, K> {
    DualTensor(
        t.0.map(|row| {
            row.map(|h| Hmd::from_coefficients(h.re.c.map(Dd::new), h.du.c.map(Dd::new)))
        }),
    )
}
