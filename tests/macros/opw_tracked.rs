//! `#[opw(tracked = true)]`: `ik_tracked_flat`, the typed `ik_tracked` and the batch
//! `ik_tracked_many` equal the runtime's `OpwArm::inverse_tracked` (the running error
//! bound), constant parameters (the KUKA KR6 R700 sixx) and runtime parameters; near the
//! wrist singularity it accepts accurate slots that `ik`'s conditioning rule rejects.

use super::opw::{calibrated, kuka};
use hmd_runtime::{Hmd, HyperState, OpwSolution};
use hmd_test_kit::Rng;

#[hmd_macros::opw(
    order = 2,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0],
    sign_corrections = [-1, 1, 1, -1, 1, -1],
    tracked = true,
)]
struct Kr6Tracked2;

#[hmd_macros::opw(order = 1, params = runtime, tracked = true)]
struct OpwTrackedRuntime1;

/// Random joints; joint 5 at `q5` where given (near the wrist singularity).
fn joints<const K: usize>(rng: &mut Rng, q5: Option<f64>) -> [Hmd<f64, K>; 6] {
    core::array::from_fn(|j| {
        let re = core::array::from_fn(|c| match (c, j, q5) {
            (0, 4, Some(q5)) => q5,
            (0, _, _) => rng.uniform(-2.5, 2.5),
            _ => rng.uniform(-0.5, 0.5),
        });
        Hmd::from_coefficients(re, [0.0; K])
    })
}

/// The macro's solution against the runtime's: status words identical, joints within 4
/// ulps, the bound within 1e-9 relative (equal where infinite), residuals small on valid
/// slots. Returns (valid slots, of them rejected by the rule of `plain`).
fn same<const K: usize>(
    got: &OpwSolution<K>,
    want: &OpwSolution<K>,
    plain: &OpwSolution<K>,
) -> (usize, usize) {
    let (mut valid, mut rescued) = (0, 0);
    for (i, ((g, w), p)) in got
        .branches
        .iter()
        .zip(&want.branches)
        .zip(&plain.branches)
        .enumerate()
    {
        assert_eq!(g.status, w.status, "slot {i}");
        for (a, b) in g.joints.iter().zip(&w.joints) {
            for (x, y) in a.re.c.iter().zip(&b.re.c) {
                let tol = 4.0 * f64::EPSILON * 1f64.max(x.abs()).max(y.abs());
                let nan = x.is_nan() && y.is_nan();
                assert!(
                    x == y || nan || (x - y).abs() <= tol,
                    "slot {i}: {x:e} {y:e}"
                );
            }
        }
        let (e, f) = (g.error_estimate, w.error_estimate);
        assert!(
            e == f || (e - f).abs() <= 1e-9 * f.abs(),
            "slot {i}: bound {e:e}, runtime {f:e}"
        );
        if g.status.is_valid() {
            assert!(g.fk_residual < 1e-9, "slot {i}: {g:?}");
            valid += 1;
            rescued += usize::from(!p.status.is_valid());
        }
        // The rule's valid slots stay valid (on these targets).
        assert!(!p.status.is_valid() || g.status.is_valid(), "slot {i}");
    }
    (valid, rescued)
}

#[test]
fn opw_tracked_kernels_equal_the_runtime() {
    let arm = kuka();
    let mut rng = Rng::new(0x0b7);
    let (mut valid, mut rescued) = (0, 0);
    // Every other case with q5 at half the order's smallest accepted measure, where the
    // rule rejects the slots of that wrist.
    let q5 = hmd_runtime::opw_min_conditioning(2) / 2.0;
    let mut targets: Vec<HyperState<3>> = Vec::new();
    for case in 0..20 {
        let target = arm.forward(&joints::<3>(&mut rng, (case % 2 == 1).then_some(q5)));
        let got = Kr6Tracked2::ik_tracked(&target);
        let (v, r) = same(
            &got,
            &arm.inverse_tracked(&target),
            &Kr6Tracked2::ik(&target),
        );
        valid += v;
        rescued += r;
        targets.push(target);
    }
    assert!(valid >= 40, "{valid} valid slots");
    assert!(
        rescued > 0,
        "no slot valid by the bound that the rule rejects"
    );

    // The batch (on SIMD lanes in optimized builds) equals the single call to rounding.
    let flat: Vec<[f64; Kr6Tracked2::TARGET_LEN]> = targets
        .iter()
        .map(|t| {
            let mut f = [0.0; Kr6Tracked2::TARGET_LEN];
            t.tensor().to_flat(&mut f).unwrap();
            f
        })
        .collect();
    let n = flat.len();
    let mut j = vec![[0.0; Kr6Tracked2::JOINTS_LEN]; n];
    let mut s = vec![[0u32; 8]; n];
    let mut e = vec![[0.0; 8]; n];
    Kr6Tracked2::ik_tracked_many(&flat, &mut j, &mut s, &mut e).unwrap();
    for i in 0..n {
        let (mut j1, mut s1, mut e1) = ([0.0; Kr6Tracked2::JOINTS_LEN], [0u32; 8], [0.0; 8]);
        Kr6Tracked2::ik_tracked_flat(&flat[i], &mut j1, &mut s1, &mut e1);
        hmd_test_kit::assert_batch_item((&j1, &s1), (&j[i], &s[i]), 15, 1e-10, "ik_tracked_many");
        for (slot, (a, b)) in e1.iter().zip(&e[i]).enumerate() {
            assert!(
                a.to_bits() == b.to_bits() || (a - b).abs() <= 1e-6 * a.abs(),
                "batch item {i} slot {slot}: {a:e} {b:e}"
            );
        }
    }
    // Lengths checked: the error names the buffer.
    let err = Kr6Tracked2::ik_tracked_many(&flat, &mut j, &mut s, &mut e[..1]).unwrap_err();
    assert!(err.to_string().contains("error"), "{err}");

    // Runtime parameters.
    let arm = calibrated();
    let q5 = hmd_runtime::opw_min_conditioning(1) / 2.0;
    let (mut valid, mut rescued) = (0, 0);
    for case in 0..20 {
        let target = arm.forward(&joints::<2>(&mut rng, (case % 2 == 1).then_some(q5)));
        let (v, r) = same(
            &OpwTrackedRuntime1::ik_tracked(&arm, &target),
            &arm.inverse_tracked(&target),
            &OpwTrackedRuntime1::ik(&arm, &target),
        );
        valid += v;
        rescued += r;
    }
    assert!(
        valid >= 40 && rescued > 0,
        "{valid} valid, {rescued} rescued"
    );
}
