//! Accuracy of finite differences (what the `fd_*` benchmarks time) against the exact
//! order-3 hyper-state inverse. Prints the error table of BENCHMARKS.md:
//! `cargo test --test fd_accuracy -- --nocapture`.
//!
//! The reference is the exact order-3 inverse at t = 0, itself checked against the
//! analytic derivatives of the joint trajectories the targets were built from.

#[path = "../benches/common/mod.rs"]
mod common;

use common::fd;
use common::fixtures::{self, ChainId};

/// Exact derivatives `[branch][joint][angle, translation][1..=3]` at t = 0.
fn exact(id: ChainId) -> fd::Estimate<3> {
    let (j, status) = fixtures::chain(id).inverse_kernel::<4>(&fixtures::target::<4>(id));
    // Reachable and finite; the order-aware status may call the fixtures' higher
    // coefficients not certifiably accurate, so the reference is checked against the
    // analytic derivatives of the trajectories instead (exact_reference_matches_...).
    assert!(status.iter().all(|s| s & 9 == 9), "{status:?}");
    core::array::from_fn(|b| {
        core::array::from_fn(|i| {
            let (a, d) = j[b][i].derivatives();
            [[a[1], a[2], a[3]], [d[1], d[2], d[3]]]
        })
    })
}

/// Largest absolute error of each derivative over both branches, joints and parts, and the
/// largest magnitude of the exact derivative (for a relative figure).
fn errors<const N: usize>(est: &fd::Estimate<N>, ex: &fd::Estimate<3>) -> ([f64; N], [f64; N]) {
    let mut err = [0.0f64; N];
    let mut mag = [0.0f64; N];
    for b in 0..2 {
        for i in 0..3 {
            for q in 0..2 {
                for n in 0..N {
                    err[n] = err[n].max((est[b][i][q][n] - ex[b][i][q][n]).abs());
                    mag[n] = mag[n].max(ex[b][i][q][n].abs());
                }
            }
        }
    }
    (err, mag)
}

fn order0(id: ChainId, s: &[hmd_runtime::DualTensor<f64, 1>]) -> Vec<fd::Sample> {
    let chain = fixtures::chain(id);
    s.iter()
        .map(|t| {
            let (j, status) = chain.inverse_kernel::<1>(t);
            // Reachable and finite; the order-aware status may call the fixtures' higher
    // coefficients not certifiably accurate, so the reference is checked against the
    // analytic derivatives of the trajectories instead (exact_reference_matches_...).
    assert!(status.iter().all(|s| s & 9 == 9), "{status:?}");
            fd::sample_of(&j)
        })
        .collect()
}

#[test]
fn exact_reference_matches_the_trajectories() {
    for id in ChainId::ALL {
        let ex = exact(id);
        let w = fixtures::waves(id);
        // One branch carries the trajectories' analytic derivatives.
        let hit = (0..2).any(|b| {
            (0..3).all(|i| {
                (0..2).all(|q| {
                    (1..=3).all(|n| (ex[b][i][q][n - 1] - w[i][q].derivative(n, 0.0)).abs() < 1e-9)
                })
            })
        });
        assert!(hit, "{id:?}: no branch has the trajectories' derivatives");
    }
}

#[test]
fn finite_difference_errors() {
    let steps = [1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4];
    println!("\nFinite differences against the exact order-3 inverse, max abs error over both");
    println!("branches, 3 joints, angle and translation (relative to the largest exact value):\n");
    println!("| chain | stencil | h | velocity | acceleration | jerk |");
    println!("|---|---|---|---|---|---|");
    for id in ChainId::ALL {
        let ex = exact(id);
        let mut jerk = Vec::new();
        for h in steps {
            let s5: [fd::Sample; 5] = order0(id, &fd::samples(id, 0.0, h, 2)).try_into().unwrap();
            let (e5, m5) = errors(&fd::central5(&s5, h), &ex);
            let s3: [fd::Sample; 3] = order0(id, &fd::samples(id, 0.0, h, 1)).try_into().unwrap();
            let (e3, m3) = errors(&fd::central3(&s3, h), &ex);
            println!(
                "| {} | 3-point (m=1) | {h:e} | {:.1e} ({:.0e}) | {:.1e} ({:.0e}) | - |",
                id.name(),
                e3[0],
                e3[0] / m3[0],
                e3[1],
                e3[1] / m3[1]
            );
            println!(
                "| {} | 5-point (m=2) | {h:e} | {:.1e} ({:.0e}) | {:.1e} ({:.0e}) | {:.1e} ({:.0e}) |",
                id.name(), e5[0], e5[0] / m5[0], e5[1], e5[1] / m5[1], e5[2], e5[2] / m5[2]
            );
            jerk.push(e5[2] / m5[2]);
            // Error bounds that hold for 1e-3 <= h <= 1e-2 on this smooth data
            // the estimates are usable but never exact.
            if (1e-3..=1e-2).contains(&h) {
                assert!(
                    e5[0] / m5[0] < 1e-5,
                    "{id:?} h={h}: 5-point velocity error {e5:?}"
                );
                assert!(
                    e5[2] / m5[2] < 1e-2,
                    "{id:?} h={h}: 5-point jerk error {e5:?}"
                );
            }
        }
        // Truncation error falls with h (second-order jerk stencil: ~ h^2).
        assert!(
            jerk[0] > 10.0 * jerk[2],
            "{id:?}: jerk error does not fall with h: {jerk:?}"
        );
        // ... until rounding takes over (~ eps / h^3): no step gives the exact result.
        assert!(
            jerk.iter().all(|&e| e > 1e-12),
            "{id:?}: FD jerk exact? {jerk:?}"
        );
    }
    println!("\nThe timed benchmarks use h = 1e-2.");
}
