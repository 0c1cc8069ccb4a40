//! Independent checks of the arcsine and arccosine recurrences (multidual and HMD), as
//! `functions.rs` does for the other functions: (a) against the plain Taylor formula,
//! with the derivative `(1 - x^2)^(-1/2)` expanded here by the binomial series in plain
//! series arithmetic; (b) against Richardson finite differences along a smooth curve;
//! (c) the dual part `f(A + eps0 B) = f(A) + eps0 B f'(A)`; (d) the edges of the domain.

mod common;

use common::Rng;
use core::f64::consts::{FRAC_PI_2, PI};
use hmd_runtime::{Hmd, Multidual};

fn pmul<const K: usize>(a: &[f64; K], b: &[f64; K]) -> [f64; K] {
    let mut c = [0.0; K];
    for i in 0..K {
        for j in 0..K - i {
            c[i + j] += a[i] * b[j];
        }
    }
    c
}

fn binom(alpha: f64, k: usize) -> f64 {
    (0..k).fold(1.0, |b, j| b * (alpha - j as f64) / (j + 1) as f64)
}

/// `(1 - x^2)^(-1/2)` for a series x with |x0| < 1, by the binomial series in
/// `w = (1 - x^2) / (1 - x0^2) - 1` (nilpotent), and the same over absolute values.
fn inv_sqrt_one_minus_sq<const K: usize>(x: &[f64; K]) -> ([f64; K], [f64; K]) {
    let c0 = 1.0 - x[0] * x[0];
    let x2 = pmul(x, x);
    let mut w: [f64; K] = core::array::from_fn(|k| -x2[k] / c0);
    w[0] = 0.0;
    let wa = w.map(f64::abs);
    let (mut p, mut pa) = ([0.0; K], [0.0; K]);
    p[0] = 1.0;
    pa[0] = 1.0;
    let (mut sum, mut abs) = ([0.0; K], [0.0; K]);
    for j in 0..K {
        let b = binom(-0.5, j);
        for i in 0..K {
            sum[i] += b * p[i];
            abs[i] += b.abs() * pa[i];
        }
        p = pmul(&p, &w);
        pa = pmul(&pa, &wa);
    }
    let f = c0.powf(-0.5);
    (sum.map(|v| v * f), abs.map(|v| v * f))
}

/// asin of a series: theta0 = asin(x0), theta' = x' g with g = (1 - x^2)^(-1/2).
fn asin_ref<const K: usize>(x: &[f64; K]) -> ([f64; K], [f64; K]) {
    let (g, ga) = inv_sqrt_one_minus_sq(x);
    let xp: [f64; K] = core::array::from_fn(|k| {
        if k + 1 < K {
            (k + 1) as f64 * x[k + 1]
        } else {
            0.0
        }
    });
    let d = pmul(&xp, &g);
    let da = pmul(&xp.map(f64::abs), &ga);
    let mut t = [0.0; K];
    let mut s = [0.0; K];
    t[0] = x[0].asin();
    s[0] = t[0].abs().max(1.0);
    for k in 1..K {
        t[k] = d[k - 1] / k as f64;
        s[k] = da[k - 1] / k as f64;
    }
    (t, s)
}

fn close<const K: usize>(got: &[f64; K], want: &[f64; K], scale: &[f64; K], tol: f64, what: &str) {
    for k in 0..K {
        let e = (got[k] - want[k]).abs();
        assert!(
            e <= tol * scale[k].max(1e-300),
            "{what}: coefficient {k}: got {} want {} (error {e:e})\n got {got:?}\nwant {want:?}",
            got[k],
            want[k]
        );
    }
}

fn taylor_checks<const K: usize>(cases: usize, seed: u64) {
    let mut rng = Rng::new(seed);
    for case in 0..cases {
        let mut x: [f64; K] = core::array::from_fn(|_| rng.uniform(-1.0, 1.0));
        x[0] = rng.uniform(-0.95, 0.95);
        let b: [f64; K] = core::array::from_fn(|_| rng.uniform(-1.0, 1.0));
        let what = format!("K = {K}, case {case}, x = {x:?}");
        let (want, scale) = asin_ref(&x);
        let mx = Multidual::from_coefficients(x);
        close(&mx.asin().c, &want, &scale, 1e-12, &format!("{what} asin"));
        let mut want_c = want.map(|v| -v);
        want_c[0] = x[0].acos();
        close(
            &mx.acos().c,
            &want_c,
            &scale,
            1e-12,
            &format!("{what} acos"),
        );
        // (c) HMD dual part: B (1 - A^2)^(-1/2), and minus that for acos.
        let (g, ga) = inv_sqrt_one_minus_sq(&x);
        let du = pmul(&b, &g);
        let du_scale = pmul(&b.map(f64::abs), &ga);
        let h = Hmd::from_coefficients(x, b);
        let (ha, hc) = (h.asin(), h.acos());
        close(
            &ha.re.c,
            &want,
            &scale,
            1e-12,
            &format!("{what} HMD asin re"),
        );
        close(
            &ha.du.c,
            &du,
            &du_scale,
            1e-12,
            &format!("{what} HMD asin du"),
        );
        close(
            &hc.re.c,
            &want_c,
            &scale,
            1e-12,
            &format!("{what} HMD acos re"),
        );
        close(
            &hc.du.c,
            &du.map(|v| -v),
            &du_scale,
            1e-12,
            &format!("{what} HMD acos du"),
        );
        // Consistency with the crate's own sine: sin(asin x) = x, asin + acos = pi / 2.
        let sa = mx.asin().sin();
        close(&sa.c, &x, &scale, 1e-12, &format!("{what} sin(asin)"));
        let sum = mx.asin() + mx.acos();
        let mut half_pi = [0.0; K];
        half_pi[0] = FRAC_PI_2;
        close(
            &sum.c,
            &half_pi,
            &scale,
            1e-12,
            &format!("{what} asin + acos"),
        );
    }
}

#[test]
fn taylor_formula() {
    taylor_checks::<1>(50, 1);
    taylor_checks::<2>(50, 2);
    taylor_checks::<4>(50, 4);
    taylor_checks::<6>(40, 6);
    taylor_checks::<9>(40, 9);
}

fn fd(g: impl Fn(f64) -> f64) -> [f64; 3] {
    let d1 = |h: f64| (g(h) - g(-h)) / (2.0 * h);
    let d2 = |h: f64| (g(h) - 2.0 * g(0.0) + g(-h)) / (h * h);
    let d3 = |h: f64| (g(2.0 * h) - 2.0 * g(h) + 2.0 * g(-h) - g(-2.0 * h)) / (2.0 * h * h * h);
    let rich = |d: &dyn Fn(f64) -> f64, h: f64| (4.0 * d(h / 2.0) - d(h)) / 3.0;
    [rich(&d1, 2e-3), rich(&d2, 1e-2), rich(&d3, 1e-2)]
}

#[test]
fn finite_differences() {
    let mut rng = Rng::new(0xFD);
    for case in 0..40 {
        let mut c: [f64; 5] = core::array::from_fn(|_| rng.uniform(-0.3, 0.3));
        c[0] = rng.uniform(-0.8, 0.8);
        let curve = move |t: f64| c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * c[4])));
        let x = Multidual::<f64, 4>::from_coefficients([c[0], c[1], c[2], c[3]]);
        for (name, got, f) in [
            ("asin", x.asin().derivatives(), f64::asin as fn(f64) -> f64),
            ("acos", x.acos().derivatives(), f64::acos),
        ] {
            let approx = fd(|t| f(curve(t)));
            for (k, tol) in [(1, 1e-8), (2, 1e-7), (3, 1e-6)] {
                let e = (got[k] - approx[k - 1]).abs();
                assert!(
                    e <= tol * got.iter().fold(1.0f64, |m, v| m.max(v.abs())),
                    "case {case} {name}: derivative {k}: {} vs {} (x = {c:?})",
                    got[k],
                    approx[k - 1]
                );
            }
        }
    }
}

#[test]
fn edges_of_the_domain() {
    // At |x0| = 1 the values are exact and the higher coefficients are not finite
    // (the derivative is infinite there), never silently wrong.
    for (x0, asin0, acos0) in [(1.0, FRAC_PI_2, 0.0), (-1.0, -FRAC_PI_2, PI)] {
        let c = Multidual::<f64, 1>::constant(x0);
        assert_eq!((c.asin().c[0], c.acos().c[0]), (asin0, acos0));
        let x = Multidual::<f64, 3>::from_coefficients([x0, 0.5, 0.1]);
        let (a, b) = (x.asin(), x.acos());
        assert_eq!((a.c[0], b.c[0]), (asin0, acos0));
        assert!(!a.c[1].is_finite() && !b.c[1].is_finite(), "{a:?} {b:?}");
        let h = Hmd::<f64, 3>::from_coefficients([x0, 0.5, 0.1], [0.2, 0.0, 0.0]);
        assert!(!h.asin().du.c[0].is_finite() && !h.acos().du.c[0].is_finite());
    }
    // Outside the domain: NaN everywhere.
    let x = Multidual::<f64, 3>::from_coefficients([1.5, 0.1, 0.0]);
    assert!(x.asin().c.iter().chain(&x.acos().c).all(|v| v.is_nan()));
    // Near the edge, x0 = 1 - 1e-10: the real parts keep full accuracy (no cancellation
    // in 1 - x0^2), and the series follows the Taylor formula.
    let x0 = 1.0 - 1e-10;
    let c = Multidual::<f64, 1>::constant(x0);
    assert!((c.acos().c[0] - x0.acos()).abs() <= 1e-15 * x0.acos());
    assert!((c.asin().c[0] - x0.asin()).abs() <= 1e-15);
    let xs = [x0, 1e-12, 1e-13, 0.0];
    let (want, scale) = asin_ref(&xs);
    close(
        &Multidual::from_coefficients(xs).asin().c,
        &want,
        &scale,
        1e-9,
        "near 1",
    );
}

#[test]
fn f32_smoke() {
    let x = Hmd::<f32, 4>::from_coefficients([0.4, 0.3, -0.2, 0.1], [0.5, -0.4, 0.3, 0.2]);
    let y = Hmd::<f64, 4>::from_coefficients([0.4, 0.3, -0.2, 0.1], [0.5, -0.4, 0.3, 0.2]);
    for (a, b) in [(x.asin(), y.asin()), (x.acos(), y.acos())] {
        for (u, v) in
            a.re.c
                .iter()
                .chain(&a.du.c)
                .zip(b.re.c.iter().chain(&b.du.c))
        {
            assert!(
                (f64::from(*u) - v).abs() <= 1e-5 * v.abs().max(1.0),
                "{a:?} vs {b:?}"
            );
        }
    }
}
