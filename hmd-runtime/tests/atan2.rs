//! atan2 where a naive implementation breaks: exactly at `Re x = 0` (both signs of y)
//! with non-trivial higher coefficients, and across the branch cut at pi
//! (`y = +0.0 / -0.0` with `x < 0`).

mod common;

use common::angle_diff;
use core::f64::consts::PI;
use hmd_runtime::{Hmd, Multidual};

const K: usize = 6;

/// Rotates the plane vector (x, y) by `phi`: atan2 of the result is atan2(y, x) + phi.
fn rotate(x: &Hmd<f64, K>, y: &Hmd<f64, K>, phi: f64) -> (Hmd<f64, K>, Hmd<f64, K>) {
    let (s, c) = phi.sin_cos();
    (x.scale(c) - y.scale(s), x.scale(s) + y.scale(c))
}

fn assert_same_angle(a: &Hmd<f64, K>, b: &Hmd<f64, K>, tol: f64, what: &str) {
    assert!(
        angle_diff(a.re.c[0], b.re.c[0]).abs() <= tol,
        "{what}: angles {} vs {}",
        a.re.c[0],
        b.re.c[0]
    );
    for k in 0..K {
        let e_re = if k == 0 { 0.0 } else { a.re.c[k] - b.re.c[k] };
        let e_du = a.du.c[k] - b.du.c[k];
        assert!(
            e_re.abs() <= tol && e_du.abs() <= tol,
            "{what}: coefficient {k}: {a:?} vs {b:?}"
        );
    }
}

/// Derivatives 1..=3 of `g` at `t0`: central differences with one Richardson step.
fn fd(g: impl Fn(f64) -> f64, t0: f64) -> [f64; 3] {
    let d1 = |h: f64| (g(t0 + h) - g(t0 - h)) / (2.0 * h);
    let d2 = |h: f64| (g(t0 + h) - 2.0 * g(t0) + g(t0 - h)) / (h * h);
    let d3 = |h: f64| {
        (g(t0 + 2.0 * h) - 2.0 * g(t0 + h) + 2.0 * g(t0 - h) - g(t0 - 2.0 * h)) / (2.0 * h * h * h)
    };
    let rich = |d: &dyn Fn(f64) -> f64, h: f64| (4.0 * d(h / 2.0) - d(h)) / 3.0;
    [rich(&d1, 2e-3), rich(&d2, 1e-2), rich(&d3, 1e-2)]
}

fn series(c: [f64; K], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ck| acc * t + ck)
}

fn check_fd(theta: &Multidual<f64, K>, g: impl Fn(f64) -> f64, what: &str) {
    let exact = theta.derivatives();
    let approx = fd(g, 0.0);
    for (k, tol) in [(1, 1e-8), (2, 1e-7), (3, 1e-6)] {
        assert!(
            (exact[k] - approx[k - 1]).abs() <= tol * exact[k].abs().max(1.0),
            "{what}: derivative {k}: exact {} vs finite difference {}",
            exact[k],
            approx[k - 1]
        );
    }
}

#[test]
fn at_zero_real_part_of_x() {
    for y0 in [1.3, -1.3, 1e-3, -1e-3] {
        let x = Hmd::<f64, K>::from_coefficients(
            [0.0, 0.7, -0.2, 0.4, 0.1, -0.3],
            [0.5, -0.1, 0.3, 0.2, -0.4, 0.6],
        );
        let y = Hmd::<f64, K>::from_coefficients(
            [y0, -0.4, 0.9, 0.2, -0.5, 0.3],
            [-0.2, 0.4, 0.1, -0.6, 0.3, 0.2],
        );
        assert_eq!(x.re.c[0], 0.0);
        let th = y.atan2(&x);
        assert_eq!(th.re.c[0], y0.signum() * PI / 2.0, "y0 = {y0}");
        assert!(th.re.c.iter().chain(&th.du.c).all(|v| v.is_finite()));
        // Rotating the argument by phi shifts the angle by phi and changes nothing else;
        // the rotated x has a non-zero real part.
        // Relative to the largest coefficient (large for small |y0|: the angle turns fast).
        let scale = th
            .re
            .c
            .iter()
            .chain(&th.du.c)
            .fold(1.0f64, |m, v| m.max(v.abs()));
        let tol = 1e-12 * scale;
        for phi in [0.7, -0.7, 2.5] {
            let (xr, yr) = rotate(&x, &y, phi);
            assert!(xr.re.c[0].abs() > 1e-4);
            let mut shifted = yr.atan2(&xr);
            shifted.re.c[0] -= phi;
            assert_same_angle(&th, &shifted, tol, &format!("y0 = {y0}, phi = {phi}"));
        }
        // Against finite differences of f64 atan2 along the curves x(t), y(t).
        if y0.abs() > 0.5 {
            check_fd(
                &th.re,
                |t| series(y.re.c, t).atan2(series(x.re.c, t)),
                &format!("y0 = {y0}"),
            );
            // The dual part is the differential in the direction (dx, dy) = (x.du, y.du).
            let h = 1e-6;
            let dir = |s: f64| {
                (Multidual::from_coefficients(y.re.c)
                    + Multidual::from_coefficients(y.du.c).scale(s))
                .atan2(
                    &(Multidual::from_coefficients(x.re.c)
                        + Multidual::from_coefficients(x.du.c).scale(s)),
                )
            };
            let (p, m) = (dir(h), dir(-h));
            for k in 0..K {
                let fd = (p.c[k] - m.c[k]) / (2.0 * h);
                assert!(
                    (fd - th.du.c[k]).abs() <= 1e-7 * th.du.c[k].abs().max(1.0),
                    "du[{k}]: {fd} vs {}",
                    th.du.c[k]
                );
            }
        }
    }
}

#[test]
fn branch_cut_at_pi() {
    let x = Hmd::<f64, K>::from_coefficients(
        [-1.2, 0.3, -0.5, 0.2, 0.4, -0.1],
        [0.3, 0.2, -0.1, 0.5, -0.3, 0.2],
    );
    let y_with = |y0: f64| {
        Hmd::<f64, K>::from_coefficients(
            [y0, 0.8, 0.1, -0.6, 0.2, 0.3],
            [-0.4, 0.1, 0.6, -0.2, 0.1, -0.5],
        )
    };
    let plus = y_with(0.0).atan2(&x);
    let minus = y_with(-0.0).atan2(&x);
    assert_eq!(plus.re.c[0], PI);
    assert_eq!(minus.re.c[0], -PI);
    // The higher coefficients do not depend on the side of the cut.
    assert_eq!(plus.re.c[1..], minus.re.c[1..]);
    assert_eq!(plus.du.c, minus.du.c);
    // Continuity across the cut: just above and just below agree with the value at it.
    for eps in [1e-9, -1e-9] {
        let near = y_with(eps).atan2(&x);
        assert!(angle_diff(near.re.c[0], plus.re.c[0]).abs() < 1e-8);
        assert_same_angle(&near, &plus, 1e-7, &format!("y0 = {eps}"));
    }
    // Rotated away from the cut: same coefficients, angle shifted by phi.
    let (xr, yr) = rotate(&x, &y_with(0.0), 1.0);
    let mut shifted = yr.atan2(&xr);
    shifted.re.c[0] -= 1.0;
    assert_same_angle(&plus, &shifted, 1e-12, "rotated by 1");
    // Finite differences of the f64 angle along the curve, unwrapped around pi (the f64
    // atan2 jumps by 2 pi where the curve crosses the negative x axis at t = 0).
    let g = |t: f64| {
        let a = series(y_with(0.0).re.c, t).atan2(series(x.re.c, t));
        PI + angle_diff(a, PI)
    };
    check_fd(&plus.re, g, "across the cut");
}
