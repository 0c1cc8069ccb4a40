//! The num-dual version of Algorithm 1 (benches/common/num_dual_ik.rs) computes what the
//! runtime computes, so the benchmark compares equal work. Reference values are
//! independent: the joints the targets were built from (forward kinematics).

#[path = "../benches/common/mod.rs"]
mod common;

use common::fixtures::{self, ChainId};
use common::num_dual_ik::{self as nd, TimeSeries};

fn check<T: TimeSeries, const K: usize>(id: ChainId) {
    let chain = fixtures::chain(id);
    let target = fixtures::target::<K>(id);
    let (joints, status) = chain.inverse_kernel(&target);
    let expected = fixtures::flat_joints(&joints);

    let lines = fixtures::axes(id).map(|(u, m)| nd::line::<T>(u, m));
    let ndt = nd::target::<T, K>(&target);
    let (nj, ns) = nd::inverse::<T>(&lines, &ndt);
    let got = nd::joints_flat::<T>(&nj);
    let err = fixtures::max_rel_diff(&got, &expected);
    assert!(
        err < 1e-10,
        "{id:?} order {}: num-dual differs from the runtime by {err:e}",
        K - 1
    );
    assert_eq!(ns, status, "{id:?} order {}: status words differ", K - 1);
    assert_eq!(
        status,
        [15, 15],
        "{id:?} order {}: both branches valid",
        K - 1
    );

    // One branch reproduces the joints the target was built from (angles mod 2 pi).
    let truth = fixtures::joints::<K>(id);
    let hit = (0..2).any(|b| {
        (0..3).all(|j| {
            let (h, t) = (&nj[b][j], &truth[j]);
            let da = h.re.derivative(0) - t.re.c[0];
            let wrapped = da - std::f64::consts::TAU * (da / std::f64::consts::TAU).round();
            wrapped.abs() < 1e-9
                && (1..K).all(|n| {
                    let f: f64 = (1..=n).map(|i| i as f64).product();
                    (h.re.derivative(n) / f - t.re.c[n]).abs() < 1e-8
                })
                && (0..K).all(|n| {
                    let f: f64 = (1..=n).map(|i| i as f64).product();
                    (h.eps.derivative(n) / f - t.du.c[n]).abs() < 1e-8
                })
        })
    });
    assert!(
        hit,
        "{id:?} order {}: no branch reproduces the joints",
        K - 1
    );
}

#[test]
fn num_dual_equals_runtime_orders_0_to_3() {
    for id in ChainId::ALL {
        check::<f64, 1>(id);
        check::<num_dual::Dual64, 2>(id);
        check::<num_dual::Dual2_64, 3>(id);
        check::<num_dual::Dual3_64, 4>(id);
    }
}

#[test]
fn num_dual_nested_equals_runtime_orders_4_6_8() {
    for id in ChainId::ALL {
        check::<num_dual::Dual2<num_dual::Dual2_64>, 5>(id);
        check::<num_dual::Dual3<num_dual::Dual3_64>, 7>(id);
        check::<num_dual::Dual3<num_dual::Dual3<num_dual::Dual2_64>>, 9>(id);
    }
}

#[test]
fn num_dual_reproduces_the_paper_example() {
    // Fig. 1 target and Fig. 2 solutions as printed (9 digits), from the test kit.
    let p = hmd_test_kit::paper::example();
    let h = |c: &hmd_test_kit::paper::Coefficients| {
        hmd_runtime::Hmd::<f64, 4>::from_coefficients(c.re, c.du)
    };
    let tensor = hmd_runtime::DualTensor(p.target.map(|row| row.map(|c| h(&c))));
    let lines = fixtures::axes(ChainId::Paper).map(|(u, m)| nd::line::<num_dual::Dual3_64>(u, m));
    let (nj, status) = nd::inverse(&lines, &nd::target::<num_dual::Dual3_64, 4>(&tensor));
    assert_eq!(status, [15, 15]);
    let got = nd::joints_flat(&nj);
    let fig2: Vec<f64> = (0..2)
        .flat_map(|b| (0..3).map(move |j| (b, j)))
        .flat_map(|(b, j)| {
            let e = h(&p.fig2[b][j]);
            e.re.c.into_iter().chain(e.du.c)
        })
        .collect();
    for (i, (g, f)) in got.iter().zip(&fig2).enumerate() {
        // Angles may differ by 2 pi at eps^0 (Fig. 2 prints alpha1 = pi for branch 0).
        let mut d = g - f;
        if i % 8 == 0 {
            d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
        }
        assert!(
            d.abs() < 1e-8 * f.abs().max(1.0),
            "coefficient {i}: {g} vs Fig. 2 {f}"
        );
    }
}
