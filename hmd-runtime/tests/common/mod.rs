//! Helpers shared by the integration tests: a small deterministic PRNG, random chains
//! and joint hyper-states, and plain f64 vector algebra written independently of the crate.
#![allow(dead_code)]

use hmd_runtime::{Chain3C, Hmd, Line};

pub use hmd_test_kit::Rng;

/// The chain of the paper's example (Fig. 1, corrected u2), from the test kit.
pub fn paper_chain() -> Chain3C<f64> {
    let p = hmd_test_kit::paper::example();
    Chain3C::new(core::array::from_fn(|i| {
        Line::new(p.directions[i], p.moments[i]).expect("unit line")
    }))
    .expect("valid chain")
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

/// `v` rotated by `angle` about the unit vector `u` (Rodrigues, independent of the crate).
pub fn rotate(u: [f64; 3], angle: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let x = cross(u, v);
    let uv = dot(u, v);
    [0, 1, 2].map(|i| v[i] * c + x[i] * s + u[i] * uv * (1.0 - c))
}

/// The alpha2 in [-pi, pi) that makes `|u1 x R2 u3|` smallest for directions `u` (the
/// degenerate set, Eq. 22), by a scan and golden-section refinement on real parts.
pub fn degenerate_alpha2(u: [[f64; 3]; 3]) -> f64 {
    let g = |a: f64| norm(cross(u[0], rotate(u[1], a, u[2])));
    let mut best = 0.0;
    for i in 0..720 {
        let a = -core::f64::consts::PI + i as f64 * core::f64::consts::TAU / 720.0;
        if g(a) < g(best) {
            best = a;
        }
    }
    let (mut lo, mut hi) = (best - 0.01, best + 0.01);
    for _ in 0..100 {
        let (x1, x2) = (lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo));
        if g(x1) < g(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    0.5 * (lo + hi)
}
