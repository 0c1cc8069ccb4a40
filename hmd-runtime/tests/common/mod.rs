//! Helpers shared by the integration tests: a small deterministic PRNG, random chains
//! and joint hyper-states, and plain f64 vector algebra written independently of the crate.
#![allow(dead_code)]

use hmd_runtime::{Chain3C, Hmd, Line};

/// SplitMix64: small, deterministic, good enough for test data.
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A uniformly distributed unit vector.
    pub fn unit_vector(&mut self) -> [f64; 3] {
        loop {
            let v = [0, 1, 2].map(|_| self.uniform(-1.0, 1.0));
            let n = norm(v);
            if n > 0.1 && n <= 1.0 {
                return v.map(|x| x / n);
            }
        }
    }

    /// A point in the cube [-s, s]^3.
    pub fn point(&mut self, s: f64) -> [f64; 3] {
        [0, 1, 2].map(|_| self.uniform(-s, s))
    }
}

pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

pub fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| dot(m[i], v))
}

/// The difference of two angles wrapped to [-pi, pi].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    let tau = core::f64::consts::TAU;
    let d = (a - b).rem_euclid(tau);
    if d > core::f64::consts::PI {
        d - tau
    } else {
        d
    }
}

/// A random chain: random unit directions, random points in [-1, 1]^3; consecutive
/// directions whose sine is below `min_sine` are regenerated.
pub fn random_chain(rng: &mut Rng, min_sine: f64) -> Chain3C<f64> {
    loop {
        let u = [0, 1, 2].map(|_| rng.unit_vector());
        if norm(cross(u[1], u[0])) < min_sine || norm(cross(u[1], u[2])) < min_sine {
            continue;
        }
        let lines = [0, 1, 2].map(|i| Line::through_point(u[i], rng.point(1.0)).unwrap());
        return Chain3C::new(lines).expect("axes checked non-parallel");
    }
}

/// A random joint hyper-state: angle in [-pi, pi], every other coefficient in [-s, s].
pub fn random_joint<const K: usize>(rng: &mut Rng, s: f64) -> Hmd<f64, K> {
    let pi = core::f64::consts::PI;
    let mut re = [0.0; K];
    let mut du = [0.0; K];
    re[0] = rng.uniform(-pi, pi);
    for r in re.iter_mut().skip(1) {
        *r = rng.uniform(-s, s);
    }
    for d in du.iter_mut() {
        *d = rng.uniform(-s, s);
    }
    Hmd::from_coefficients(re, du)
}

/// The conditioning of a target for a chain, from real parts only (Eq. 25-29, 22),
/// computed here independently of the crate:
/// `(d / sqrt(a^2 + b^2), |u1 x R u3|)`, both in [0, 1].
pub fn conditioning(chain: &Chain3C<f64>, r: &[[f64; 3]; 3]) -> (f64, f64) {
    let [u1, u2, u3] = chain.lines().map(|l| l.direction());
    let a = dot(cross(u2, u1), cross(u2, u3));
    let b = dot(u1, cross(u2, u3));
    let ru3 = mat_vec(r, u3);
    let c = dot(u1, ru3) - dot(u1, u2) * dot(u2, u3);
    let rr = a * a + b * b;
    let d = ((rr - c * c).max(0.0) / rr).sqrt();
    (d, norm(cross(u1, ru3)))
}

/// Largest absolute coefficient of a set of HMD numbers (at least 1).
pub fn scale<const K: usize>(xs: &[Hmd<f64, K>]) -> f64 {
    let mut s = 1.0f64;
    for x in xs {
        for v in x.re.c.iter().chain(x.du.c.iter()) {
            s = s.max(v.abs());
        }
    }
    s
}
