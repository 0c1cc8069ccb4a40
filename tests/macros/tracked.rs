//! `#[chain3c(tracked = true)]`: `ik_tracked_flat` and the typed `ik_tracked` equal the
//! runtime's `Chain3C::inverse_tracked` (the running error bound), constant and runtime
//! axes; its status accepts every branch `ik` accepts on these targets.

use hmd_runtime::{Chain3C, Hmd, Line};

#[hmd_macros::chain3c(
    order = 2,
    tracked = true,
    joint(direction = [0.3, -0.5, 0.8], point = [0.1, 0.2, -0.3]),
    joint(direction = [-0.6, 0.2, 0.4], point = [0.5, -0.1, 0.7]),
    joint(direction = [0.1, 0.9, -0.2], point = [-0.4, 0.6, 1.1]),
)]
pub struct Tracked2;

#[hmd_macros::chain3c(order = 1, axes = runtime, tracked = true)]
pub struct TrackedRuntime1;

fn joints<const K: usize>(rng: &mut hmd_test_kit::Rng) -> [Hmd<f64, K>; 3] {
    core::array::from_fn(|_| {
        let re = core::array::from_fn(|_| rng.uniform(-1.5, 1.5));
        let du = core::array::from_fn(|_| rng.uniform(-1.0, 1.0));
        Hmd::from_coefficients(re, du)
    })
}

fn same<const K: usize>(got: &hmd_runtime::Solution<K>, want: &hmd_runtime::Solution<K>) {
    for (g, w) in got.branches.iter().zip(&want.branches) {
        assert_eq!(g.status, w.status);
        assert_eq!(g.joints, w.joints, "joints bit-equal");
        assert_eq!(g.error_estimate.to_bits(), w.error_estimate.to_bits());
        assert!(g.fk_residual < 1e-9, "{g:?}");
    }
}

#[test]
fn tracked_kernels_equal_the_runtime() {
    let mut rng = hmd_test_kit::Rng::new(0x7ac);
    let chain = Tracked2::chain();
    let mut valid = 0;
    for _ in 0..20 {
        let target = chain.forward(&joints::<3>(&mut rng));
        let got = Tracked2::ik_tracked(target.tensor());
        same(&got, &chain.inverse_tracked(&target));
        let plain = Tracked2::ik(target.tensor());
        for (t, p) in got.branches.iter().zip(&plain.branches) {
            assert!(!p.status.is_valid() || t.status.is_valid(), "{t:?} {p:?}");
            valid += t.status.is_valid() as usize;
        }
    }
    assert!(valid > 0, "no valid branch: the comparison proves nothing");

    // The batch (on SIMD lanes where the CPU has them) equals the single call to rounding.
    let targets: Vec<[f64; Tracked2::TARGET_LEN]> = (0..5)
        .map(|_| {
            let t = chain.forward(&joints::<3>(&mut rng));
            core::array::from_fn(|i| {
                let (entry, c) = (i / 6, i % 6);
                let h = t.tensor().0[entry / 3][entry % 3];
                if c < 3 {
                    h.re.c[c]
                } else {
                    h.du.c[c - 3]
                }
            })
        })
        .collect();
    let mut j = vec![[0.0; Tracked2::JOINTS_LEN]; 5];
    let mut s = vec![[0u32; 2]; 5];
    let mut e = vec![[0.0; 2]; 5];
    Tracked2::ik_tracked_many(&targets, &mut j, &mut s, &mut e).unwrap();
    for i in 0..5 {
        let (mut j1, mut s1, mut e1) = ([0.0; Tracked2::JOINTS_LEN], [0u32; 2], [0.0; 2]);
        Tracked2::ik_tracked_flat(&targets[i], &mut j1, &mut s1, &mut e1);
        // On SIMD lanes: the single call to rounding (the bounds within 1e-8 of themselves).
        hmd_test_kit::assert_batch_item((&j1, &s1), (&j[i], &s[i]), 15, 1e-10, "ik_tracked_many");
        for (a, b) in e1.iter().zip(&e[i]) {
            assert!(
                (a - b).abs() <= 1e-8 * a.abs() || a.to_bits() == b.to_bits(),
                "{a:e} {b:e}"
            );
        }
    }

    let lines = [
        Line::through_point([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]).unwrap(),
        Line::through_point([1.0, 0.2, 0.0], [0.0, 0.0, 0.4]).unwrap(),
        Line::through_point([0.0, 1.0, 0.3], [0.3, 0.0, 0.7]).unwrap(),
    ];
    let chain = Chain3C::new(lines).unwrap();
    for _ in 0..10 {
        let target = chain.forward(&joints::<2>(&mut rng));
        same(
            &TrackedRuntime1::ik_tracked(&lines, target.tensor()),
            &chain.inverse_tracked(&target),
        );
    }
}
