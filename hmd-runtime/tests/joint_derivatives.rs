//! The joint velocity, acceleration and jerk of the order-3 solution against central
//! finite differences of order-0 solutions along a smooth trajectory (same branch
//! tracked). Prints the accuracy gap (run with `--nocapture`).

#![allow(clippy::needless_range_loop)] // index loops mirror the formulas

mod common;

use common::{angle_diff, random_chain, Rng};
use hmd_runtime::{Chain3C, Hmd, HyperState, Line};

/// Joint trajectories (angle, translation) of the three joints, in HMD arithmetic of time.
fn joints<const K: usize>(t: Hmd<f64, K>) -> [Hmd<f64, K>; 3] {
    let law = |a: f64, w: f64, p: f64, b: f64, v: f64| {
        let angle = (t.scale(w) + Hmd::constant(p)).sin().scale(a) + t.scale(0.2);
        let shift = (t.scale(v)).cos().scale(b) + t * t * 0.1;
        Hmd::new(angle.re, shift.re)
    };
    [
        law(0.9, 1.1, 0.3, 0.4, 0.7),
        law(0.7, 0.8, -1.2, -0.3, 1.3),
        law(1.2, 1.4, 2.0, 0.5, 0.9),
    ]
}

/// Order-0 IK at time t: the branch closest to `reference` (angles modulo 2 pi), as
/// (angle, translation) pairs with the angles unwrapped around the reference.
fn solve0(chain: &Chain3C<f64>, t: f64, reference: &[[f64; 2]; 3]) -> [[f64; 2]; 3] {
    let target = chain.forward(&joints::<1>(Hmd::constant(t)));
    let sol = chain.inverse(&target);
    let unwrap = |b: &hmd_runtime::Branch<1>| {
        [0, 1, 2].map(|i| {
            let j = b.joints[i];
            [
                reference[i][0] + angle_diff(j.re.c[0], reference[i][0]),
                j.du.c[0],
            ]
        })
    };
    let dist = |q: &[[f64; 2]; 3]| {
        (0..3)
            .map(|i| (q[i][0] - reference[i][0]).abs() + (q[i][1] - reference[i][1]).abs())
            .sum::<f64>()
    };
    let (a, b) = (unwrap(&sol.branches[0]), unwrap(&sol.branches[1]));
    assert!(sol.branches.iter().all(|b| b.status.is_valid()));
    if dist(&a) <= dist(&b) {
        a
    } else {
        b
    }
}

/// Central differences for derivatives 1..=3 with step h (errors O(h^2)).
fn central(f: impl Fn(f64) -> f64, h: f64) -> [f64; 3] {
    let (m2, m1, z, p1, p2) = (f(-2.0 * h), f(-h), f(0.0), f(h), f(2.0 * h));
    [
        (p1 - m1) / (2.0 * h),
        (p1 - 2.0 * z + m1) / (h * h),
        (p2 - 2.0 * p1 + 2.0 * m1 - m2) / (2.0 * h * h * h),
    ]
}

fn check(chain: &Chain3C<f64>, t0: f64, name: &str) {
    const K: usize = 4;
    let truth = joints::<K>(Hmd::variable(t0));
    let target =
        HyperState::<K>::from_time_function(t0, |t| chain.forward_tensor(&joints(t))).unwrap();
    let sol = chain.inverse(&target);
    // The branch that carries the trajectory: order-0 part equal to the truth.
    let branch = sol
        .branches
        .iter()
        .min_by(|a, b| {
            let e = |x: &hmd_runtime::Branch<K>| {
                (0..3)
                    .map(|i| angle_diff(x.joints[i].re.c[0], truth[i].re.c[0]).abs())
                    .sum::<f64>()
            };
            e(a).total_cmp(&e(b))
        })
        .unwrap();
    // Reachable and finite; whether the order-aware status certifies it or not, the
    // derivatives are checked against the trajectory's own below.
    let needed =
        hmd_runtime::Status(hmd_runtime::Status::REACHABLE.0 | hmd_runtime::Status::FINITE.0);
    assert!(branch.status.contains(needed), "{name}: {}", branch.status);
    // Exact: the order-3 IK gives the trajectory's derivatives (Table 1 reads these).
    let mut exact_err = 0.0f64;
    let exact: [([f64; K], [f64; K]); 3] = branch.joints.map(|j| j.derivatives());
    for i in 0..3 {
        let (ta, td) = truth[i].derivatives();
        for k in 1..K {
            exact_err = exact_err.max((exact[i].0[k] - ta[k]).abs());
            exact_err = exact_err.max((exact[i].1[k] - td[k]).abs());
        }
    }
    assert!(
        exact_err < 1e-10,
        "{name}: order-3 IK vs true derivatives {exact_err:e}"
    );
    let reference = [0, 1, 2].map(|i| [exact[i].0[0], exact[i].1[0]]);
    println!("{name}: order-3 IK vs the trajectory's true derivatives: {exact_err:.1e}");
    println!("{name}:     h     | FD error: velocity  acceleration  jerk");
    let mut best = [f64::INFINITY; 3];
    for h in [1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4] {
        let mut err = [0.0f64; 3];
        for i in 0..3 {
            for part in 0..2 {
                let fd = central(|s| solve0(chain, t0 + s, &reference)[i][part], h);
                for k in 1..K {
                    let ex = if part == 0 {
                        exact[i].0[k]
                    } else {
                        exact[i].1[k]
                    };
                    err[k - 1] = err[k - 1].max((fd[k - 1] - ex).abs());
                }
            }
        }
        println!(
            "{name}:  {h:8.1e} |          {:9.1e}  {:12.1e}  {:9.1e}",
            err[0], err[1], err[2]
        );
        for k in 0..3 {
            best[k] = best[k].min(err[k]);
        }
    }
    println!(
        "{name}: best FD error {:.1e} / {:.1e} / {:.1e} vs exact {exact_err:.1e}",
        best[0], best[1], best[2]
    );
    // Within finite-difference accuracy (the FD error, not the exact one, is the limit).
    assert!(best[0] < 1e-7, "{name}: velocity FD {:e}", best[0]);
    assert!(best[1] < 1e-5, "{name}: acceleration FD {:e}", best[1]);
    assert!(best[2] < 1e-3, "{name}: jerk FD {:e}", best[2]);
}

#[test]
fn order3_matches_finite_differences_of_order0() {
    let s = core::f64::consts::FRAC_1_SQRT_2;
    let paper = Chain3C::new([
        Line::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]).unwrap(),
        Line::new([s, 0.0, s], [0.5 * s, 0.0, -0.5 * s]).unwrap(),
        Line::new([-s, -s, 0.0], [1.0, -1.0, 0.0]).unwrap(),
    ])
    .unwrap();
    check(&paper, 0.25, "paper chain");
    let mut rng = Rng::new(0x7A7);
    let random = random_chain(&mut rng, 0.5);
    check(&random, -0.4, "random chain");
}
