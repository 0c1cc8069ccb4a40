//! `#[hmd_macros::opw]` in a user's crate: the macro's `ik` equals the runtime's
//! `OpwArm::inverse` (joints, status, residual, and the compiled error estimate bit for
//! bit), its `fk` equals `OpwArm::forward_tensor`, IK of FK round trips, the batch entry
//! points equal the single calls, at orders 0, 1 and 3 with constant parameters (the KUKA
//! KR6 R700 sixx) and runtime parameters.

use hmd_runtime::{Hmd, HyperState, OpwArm, OpwParameters, Status};
use hmd_test_kit::Rng;

#[hmd_macros::opw(
    order = 0,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0],
    sign_corrections = [-1, 1, 1, -1, 1, -1],
)]
struct Kr6o0;

#[hmd_macros::opw(
    order = 1,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0],
    sign_corrections = [-1, 1, 1, -1, 1, -1],
)]
struct Kr6o1;

#[hmd_macros::opw(
    order = 3,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0],
    sign_corrections = [-1, 1, 1, -1, 1, -1],
    lanes = false,
)]
struct Kr6o3;

// The lanes also in this debug build, to test them (by default only optimized builds
// have them).
#[hmd_macros::opw(order = 3, params = runtime, lanes_in_debug = true)]
struct Calibrated3;

/// The published KR6 R700 sixx (metres): the reference built by the runtime, not the macro.
pub(crate) fn kuka() -> OpwArm<f64> {
    OpwArm::new(
        OpwParameters {
            a1: 0.025,
            a2: -0.035,
            b: 0.0,
            c1: 0.400,
            c2: 0.315,
            c3: 0.365,
            c4: 0.080,
        },
        [0.0, -core::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        [-1, 1, 1, -1, 1, -1],
    )
    .unwrap()
}

/// A calibrated-looking arm: lateral offset b, small offsets, mixed signs.
pub(crate) fn calibrated() -> OpwArm<f64> {
    OpwArm::new(
        OpwParameters {
            a1: 0.15,
            a2: -0.11,
            b: 0.021,
            c1: 0.615,
            c2: 0.705,
            c3: 0.755,
            c4: 0.085,
        },
        [0.002, -1.5688, 0.001, -0.003, 0.0015, 3.1],
        [1, 1, -1, 1, -1, 1],
    )
    .unwrap()
}

fn joints<const K: usize>(rng: &mut Rng) -> [Hmd<f64, K>; 6] {
    core::array::from_fn(|_| {
        let re = core::array::from_fn(|c| {
            if c == 0 {
                rng.uniform(-2.5, 2.5)
            } else {
                rng.uniform(-0.5, 0.5)
            }
        });
        Hmd::from_coefficients(re, [0.0; K])
    })
}

/// Equal, or within 4 ulps of the larger magnitude (NaN equals NaN).
fn close(a: f64, b: f64) -> bool {
    a == b
        || (a.is_nan() && b.is_nan())
        || (a - b).abs() <= 4.0 * f64::EPSILON * 1f64.max(a.abs()).max(b.abs())
}

/// Runs the comparisons for one arm and order; `ik`, `fk` are the macro's typed functions.
fn check<const K: usize>(
    what: &str,
    arm: &OpwArm<f64>,
    ik: impl Fn(&HyperState<K>) -> hmd_runtime::OpwSolution<K>,
    fk: impl Fn(&[Hmd<f64, K>; 6]) -> hmd_runtime::DualTensor<f64, K>,
    seed: u64,
) {
    let mut rng = Rng::new(seed);
    let mut with_valid = 0;
    let n = 40;
    for case in 0..n {
        let q = joints::<K>(&mut rng);
        // FK: the macro's equals the runtime's.
        let t = fk(&q);
        let want = arm.forward_tensor(&q);
        for (g, w) in t.0.iter().flatten().zip(want.0.iter().flatten()) {
            for c in 0..K {
                assert!(
                    close(g.re.c[c], w.re.c[c]) && close(g.du.c[c], w.du.c[c]),
                    "{what} case {case}: fk"
                );
            }
        }
        // IK: the macro's equals OpwArm::inverse, branch by branch.
        let target = arm.forward(&q);
        let got = ik(&target);
        let want = arm.inverse(&target);
        for (slot, (g, w)) in got.branches.iter().zip(&want.branches).enumerate() {
            assert_eq!(g.status, w.status, "{what} case {case} slot {slot}: status");
            // The estimate from the order-0 measures equals the runtime's, bit for bit.
            assert_eq!(
                g.error_estimate.to_bits(),
                w.error_estimate.to_bits(),
                "{what} case {case} slot {slot}: error estimate {} vs {}",
                g.error_estimate,
                w.error_estimate
            );
            for (gj, wj) in g.joints.iter().zip(&w.joints) {
                for c in 0..K {
                    assert!(
                        close(gj.re.c[c], wj.re.c[c]),
                        "{what} case {case} slot {slot}: {gj:?} vs {wj:?}"
                    );
                    assert_eq!(gj.du.c[c], 0.0);
                }
            }
            assert!(
                close(g.fk_residual, w.fk_residual)
                    || (g.fk_residual - w.fk_residual).abs() < 1e-15,
                "{what} case {case} slot {slot}: residual {} vs {}",
                g.fk_residual,
                w.fk_residual
            );
        }
        // Round trip: every valid branch reaches the target, one of them is `q`.
        let valid: Vec<_> = got.valid().collect();
        if !valid.is_empty() {
            with_valid += 1;
            assert!(
                valid.iter().all(|b| b.fk_residual < 1e-9),
                "{what} case {case}"
            );
            let back = valid.iter().any(|b| {
                b.joints.iter().zip(&q).all(|(a, b)| {
                    let d0 = (a.re.c[0] - b.re.c[0]).rem_euclid(core::f64::consts::TAU);
                    d0.min(core::f64::consts::TAU - d0) < 1e-9
                        && (1..K).all(|c| (a.re.c[c] - b.re.c[c]).abs() < 1e-9)
                })
            });
            assert!(
                back || valid.len() < 8,
                "{what} case {case}: q among the valid branches"
            );
        }
    }
    assert!(
        2 * with_valid >= n,
        "{what}: {with_valid} of {n} cases with a valid branch"
    );
}

#[test]
fn macro_ik_and_fk_equal_the_runtime() {
    let arm = kuka();
    // The compile-time checked parameters are the published ones.
    assert_eq!(Kr6o3::arm(), arm);
    assert_eq!(Kr6o3::SIGN_CORRECTIONS, [-1, 1, 1, -1, 1, -1]);
    assert_eq!(
        (
            Kr6o3::K,
            Kr6o3::TARGET_LEN,
            Kr6o3::JOINTS_LEN,
            Kr6o3::STATUS_LEN
        ),
        (4, 72, 192, 8)
    );
    check::<1>("order 0", &arm, Kr6o0::ik, Kr6o0::fk, 1);
    check::<2>("order 1", &arm, Kr6o1::ik, Kr6o1::fk, 2);
    check::<4>("order 3", &arm, Kr6o3::ik, Kr6o3::fk, 3);
    let cal = calibrated();
    check::<4>(
        "order 3, runtime params",
        &cal,
        |t| Calibrated3::ik(&cal, t),
        |q| Calibrated3::fk(&cal, q),
        4,
    );
    // The same kernel with the KUKA's parameters at run time equals the constant one.
    let mut rng = Rng::new(5);
    for _ in 0..10 {
        let target = arm.forward(&joints::<4>(&mut rng));
        let (a, sa) = Calibrated3::ik_raw(&arm, target.tensor());
        let (b, sb) = Kr6o3::ik_raw(target.tensor());
        assert_eq!(sa, sb);
        for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
            assert!(
                x.re.c.iter().zip(&y.re.c).all(|(x, y)| close(*x, *y)),
                "{x:?} vs {y:?}"
            );
        }
    }
}

#[test]
fn macro_batches_equal_single_calls() {
    let arm = kuka();
    let mut rng = Rng::new(9);
    let targets: Vec<[f64; 72]> = (0..5)
        .map(|_| {
            let t = arm.forward(&joints::<4>(&mut rng));
            let flat: Vec<f64> = t
                .tensor()
                .0
                .iter()
                .flatten()
                .flat_map(|h| h.re.c.into_iter().chain(h.du.c))
                .collect();
            flat.try_into().unwrap()
        })
        .collect();
    let mut joints_many = vec![[0.0; 192]; 5];
    let mut status_many = vec![[0u32; 8]; 5];
    Kr6o3::ik_many(&targets, &mut joints_many, &mut status_many).unwrap();
    let mut par_j = vec![[0.0; 192]; 5];
    let mut par_s = vec![[0u32; 8]; 5];
    Kr6o3::ik_many_par(2, &targets, &mut par_j, &mut par_s).unwrap();
    let params = Calibrated3::params_flat(&arm);
    let mut rt_j = vec![[0.0; 192]; 5];
    let mut rt_s = vec![[0u32; 8]; 5];
    Calibrated3::ik_many(&params, &targets, &mut rt_j, &mut rt_s).unwrap();
    // Kr6o3 has `lanes = false`: its batch is the loop over the single call, equal to it
    // bit for bit. Calibrated3's batch runs on SIMD lanes (`lanes_in_debug = true`, on
    // x86-64 CPUs with AVX2 or AVX-512): equal to the single call to rounding. The
    // parallel batch equals the sequential one bit for bit (NaNs of unreachable branches
    // counted equal: their sign bit is not specified).
    let bits = |j: &[f64; 192]| j.map(|x| if x.is_nan() { u64::MAX } else { x.to_bits() });
    let mut valid = 0;
    for i in 0..5 {
        let (mut j, mut s) = ([0.0; 192], [0u32; 8]);
        Kr6o3::ik_flat(&targets[i], &mut j, &mut s);
        let what = format!("target {i}");
        let v = Status::VALID.0;
        assert_eq!(
            (bits(&j), s),
            (bits(&joints_many[i]), status_many[i]),
            "{what}: the loop batch is the single call"
        );
        hmd_test_kit::assert_batch_item((&j, &s), (&rt_j[i], &rt_s[i]), v, 1e-10, &what);
        assert_eq!(
            (bits(&par_j[i]), par_s[i]),
            (bits(&joints_many[i]), status_many[i])
        );
        valid += usize::from(s.contains(&Status::VALID.0));
    }
    assert!(valid >= 2, "{valid} of 5 targets with a valid branch");
    // The error estimates: the loop batch is the single call bit for bit; the lanes'
    // batch (its own sin, cos and atan2) to rounding, infinite exactly where the single
    // call is.
    let mut err_many = vec![[0.0; 8]; 5];
    Kr6o3::ik_error_many(&targets, &mut err_many).unwrap();
    let mut rt_err = vec![[0.0; 8]; 5];
    Calibrated3::ik_error_many(&params, &targets, &mut rt_err).unwrap();
    for i in 0..5 {
        let mut e = [0.0; 8];
        Kr6o3::ik_error_flat(&targets[i], &mut e);
        assert_eq!(
            e.map(f64::to_bits),
            err_many[i].map(f64::to_bits),
            "target {i}"
        );
        for (slot, (x, y)) in e.iter().zip(&rt_err[i]).enumerate() {
            assert!(
                x == y || (x - y).abs() <= 1e-10 * x.abs(),
                "target {i} slot {slot}: {x:e} vs {y:e}"
            );
        }
    }
    let e = Calibrated3::ik_error_many(&params, &targets[..3], &mut rt_err).unwrap_err();
    assert!(e.to_string().contains("error"), "{e}");
    // A short output slice is an error naming it, not a panic.
    let e = Kr6o3::ik_many(&targets, &mut joints_many[..4], &mut status_many).unwrap_err();
    assert!(e.to_string().contains("joints"), "{e}");
    let mut fk_t = vec![[0.0; 72]; 2];
    let fk_j = vec![[0.1; 24]; 2];
    Kr6o3::fk_many(&fk_j, &mut fk_t).unwrap();
    let mut one = [0.0; 72];
    Kr6o3::fk_flat(&fk_j[1], &mut one);
    hmd_test_kit::assert_batch_item((&one, &[15]), (&fk_t[1], &[15]), 15, 1e-13, "fk_many");
}

/// The macro's `check_params_flat` (runtime parameters) gives the bits of `OpwArm::new`'s
/// conditions written out in plain f64 (test-kit), and every bit on the parameters of a
/// checked arm.
#[test]
fn macro_params_check_names_the_failing_condition() {
    use hmd_test_kit::opw_params::{cases, expected_bits};
    let mut flags = [0u32; 1];
    Calibrated3::check_params_flat(&Calibrated3::params_flat(&calibrated()), &mut flags);
    assert_eq!(flags[0], hmd_runtime::OPW_PARAMS_VALID);
    for (what, v) in cases() {
        Calibrated3::check_params_flat(&v, &mut flags);
        assert_eq!(flags[0], expected_bits(&v), "{what}");
    }
}
