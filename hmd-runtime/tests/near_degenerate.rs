//! Near the degenerate set `R u3 -> +-u1` alpha1 and alpha3 lose no more than the
//! problem's conditioning `eps / |u1 x R u3|` (the ordinates of Eq. 34 and 37 written as
//! `-(u1 x v1) . (u1 x (u1 x w1))`; the plain triple products lost `eps / |u1 x R u3|^2`).
//! Reference: the generating joints of targets made by forward kinematics.

mod common;
use common::{cross, degenerate_alpha2, norm, rotate, Rng};
use hmd_runtime::{Chain3C, Hmd, Line};

fn angle_diff(a: f64, b: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    (a - b + PI).rem_euclid(TAU) - PI
}

#[test]
fn order_0_angles_lose_only_the_conditioning() {
    let mut rng = Rng::new(99);
    let (mut cases, mut worst) = (0, 0.0f64);
    while cases < 600 {
        // A chain with equal cone angles of u1 and u3 about u2 (or of -u1): R u3 = +-u1
        // is reached at one alpha2.
        let mut u = [0, 1, 2].map(|_| rng.unit_vector());
        let beta = rng.uniform(-3.0, 3.0);
        let s = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
        u[2] = rotate(u[1], beta, u[0]).map(|x| s * x);
        if norm(cross(u[1], u[0])) < 0.2 || norm(cross(u[1], u[2])) < 0.2 {
            continue;
        }
        let lines = [0, 1, 2].map(|i| Line::through_point(u[i], rng.point(1.0)).unwrap());
        let chain = Chain3C::new(lines).unwrap();
        let u = chain.lines().map(|l| l.direction());
        let degenerate = degenerate_alpha2(u);
        let m = rng.uniform(1e-6f64.ln(), 1e-2f64.ln()).exp();
        let truth = [
            rng.uniform(-3.0, 3.0),
            degenerate + m,
            rng.uniform(-3.0, 3.0),
        ];
        let joints = truth.map(|a| Hmd::<f64, 1>::from_dual(a, 0.0));
        let target = chain.forward(&joints);
        let nondeg = chain.conditioning(&target).nondegenerate;
        let raw = chain.inverse_raw(target.tensor());
        // The generating joints are on one of the branches.
        let err = (0..2)
            .map(|b| {
                (0..3)
                    .map(|j| angle_diff(raw.joints[b][j].re.c[0], truth[j]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        // Measured: at most ~17 eps / |u1 x R u3| (the triple products: up to 1e4 times more
        // at |u1 x R u3| = 1e-6).
        let ratio = err / (f64::EPSILON / nondeg);
        assert!(ratio < 100.0, "error {err:e} at |u1 x R u3| = {nondeg:e}");
        worst = worst.max(ratio);
        cases += 1;
    }
    println!("worst angle error: {worst:.1} eps / |u1 x R u3| over {cases} cases");
}
