//! The traced and optimized IR, interpreted over f64, equals the runtime's generic kernels.

mod common;
use common::*;
use hmd_codegen::{fk_kernel, ik_kernel, Axes};

#[test]
fn ir_matches_runtime_orders_0_to_6() {
    let paper = paper_lines();
    let mut rng = Rng::new(0x1234_5678_9abc_def1);
    for order in 0..=6 {
        let k = order + 1;
        for (label, lines) in [("paper", paper), ("random", random_lines(&mut rng))] {
            for runtime_axes in [false, true] {
                let axes = if runtime_axes {
                    Axes::Runtime
                } else {
                    Axes::Constant(lines)
                };
                let ik = ik_kernel(&spec(order, axes)).unwrap();
                let fk = fk_kernel(&spec(order, axes)).unwrap();
                let a = axes_flat(&lines);
                for case in 0..3 {
                    let joints = random_joints(&mut rng, k);
                    let target = runtime_fk(&lines, order, &joints);
                    let mut inputs: Vec<&[f64]> = if runtime_axes { vec![&a] } else { vec![] };
                    inputs.push(&joints);
                    let got = fk.eval(&inputs).unwrap();
                    let what =
                        format!("{label} fk order {order} runtime_axes {runtime_axes} case {case}");
                    assert_close(&what, &got[0], &target, 1e-13, usize::MAX);
                    let mut inputs: Vec<&[f64]> = if runtime_axes { vec![&a] } else { vec![] };
                    inputs.push(&target);
                    let got = ik.eval(&inputs).unwrap();
                    let (want, status) = runtime_ik(&lines, order, &target);
                    let what =
                        format!("{label} ik order {order} runtime_axes {runtime_axes} case {case}");
                    assert_close(&what, &got[0], &want, 1e-13, k);
                    assert_eq!(got[1], status.map(f64::from).to_vec(), "{what}: status");
                }
            }
        }
    }
}

#[test]
fn paper_example_through_ir() {
    let lines = paper_lines();
    let target = paper_target_flat();
    let ik = ik_kernel(&spec(3, Axes::Constant(lines))).unwrap();
    let got = ik.eval(&[&target]).unwrap();
    let (want, status) = runtime_ik(&lines, 3, &target);
    assert_close("paper ik", &got[0], &want, 1e-13, 4);
    assert_eq!(status, [15, 15]);
    assert_eq!(got[1], vec![15.0, 15.0]);
    // Fig. 2: alpha2 of the primary branch, -1.910633236 + 4.242640687 eps^3.
    assert!((got[0][8] + 1.910633236).abs() < 1e-9);
    assert!((got[0][11] - 4.242640687).abs() < 1e-9);
}

#[test]
fn non_finite_targets_clear_the_finite_bit() {
    let lines = paper_lines();
    for runtime_axes in [false, true] {
        let axes = if runtime_axes {
            Axes::Runtime
        } else {
            Axes::Constant(lines)
        };
        let ik = ik_kernel(&spec(2, axes)).unwrap();
        let a = axes_flat(&lines);
        let mut rng = Rng::new(99);
        let good = runtime_fk(&lines, 2, &random_joints(&mut rng, 3));
        for (i, bad) in [
            (0, f64::NAN),
            (5, f64::INFINITY),
            (17, f64::NAN),
            (40, f64::NEG_INFINITY),
        ] {
            let mut target = good.clone();
            target[i] = bad;
            let mut inputs: Vec<&[f64]> = if runtime_axes { vec![&a] } else { vec![] };
            inputs.push(&target);
            let got = ik.eval(&inputs).unwrap();
            let (_, status) = runtime_ik(&lines, 2, &target);
            for b in 0..2 {
                assert_eq!(status[b] & 8, 0, "runtime: entry {i} = {bad}");
                assert_eq!(
                    got[1][b] as u32 & 8,
                    0,
                    "generated: entry {i} = {bad}, runtime_axes {runtime_axes}"
                );
            }
            // With constant axes, `x * 0` is folded to 0 where IEEE gives NaN for x = NaN, so
            // the other bits may differ from the runtime's (documented in the crate docs);
            // with runtime axes nothing of the kind is folded and the words are equal.
            if runtime_axes {
                assert_eq!(got[1], status.map(f64::from).to_vec(), "entry {i} = {bad}");
            }
        }
    }
}

#[test]
fn axis_check_matches_chain3c_new() {
    let k = hmd_codegen::check_axes_kernel().unwrap();
    let mut rng = Rng::new(5);
    let cases = axes_cases(&mut rng);
    let mut seen = std::collections::BTreeSet::new();
    for a in &cases {
        let flags = k.eval(&[a]).unwrap()[0][0] as u32;
        assert_axes_flags(a, flags);
        seen.insert(flags);
    }
    assert!(
        seen.len() >= 4,
        "the cases exercise several outcomes: {seen:?}"
    );
}

#[test]
fn ir_matches_runtime_orders_7_to_10() {
    let mut rng = Rng::new(0xfeed);
    for order in 7..=10 {
        let k = order + 1;
        let lines = random_lines(&mut rng);
        for axes in [Axes::Constant(lines), Axes::Runtime] {
            let ik = ik_kernel(&spec(order, axes)).unwrap();
            let a = axes_flat(&lines);
            let target = runtime_fk(&lines, order, &random_joints(&mut rng, k));
            let mut inputs: Vec<&[f64]> = if axes == Axes::Runtime {
                vec![&a]
            } else {
                vec![]
            };
            inputs.push(&target);
            let got = ik.eval(&inputs).unwrap();
            let (want, status) = runtime_ik(&lines, order, &target);
            assert_close(
                &format!("ik order {order} {axes:?}"),
                &got[0],
                &want,
                1e-13,
                k,
            );
            assert_eq!(got[1], status.map(f64::from).to_vec());
        }
    }
    assert!(ik_kernel(&spec(11, Axes::Runtime)).is_err());
}

#[test]
fn ik_error_kernel_matches_the_runtime_estimate() {
    use hmd_codegen::{abi::KernelKind, kernel};
    use hmd_runtime::{Chain3C, DualTensor};
    let mut rng = Rng::new(0xe7707);
    let lines = random_lines(&mut rng);
    let chain = Chain3C::new(lines).unwrap();
    for axes in [Axes::Constant(lines), Axes::Runtime] {
        let k = kernel(KernelKind::IkError, &spec(3, axes)).unwrap();
        let a = axes_flat(&lines);
        for _ in 0..5 {
            let joints = random_joints(&mut rng, 4);
            let target = runtime_fk(&lines, 3, &joints);
            let mut inputs: Vec<&[f64]> = if axes == Axes::Runtime {
                vec![&a]
            } else {
                vec![]
            };
            inputs.push(&target);
            let got = k.eval(&inputs).unwrap();
            let tensor = DualTensor::<f64, 4>::from_flat(&target).unwrap();
            let want = chain.inverse_raw(&tensor).error;
            for b in 0..2 {
                let (g, w) = (got[0][b], want[b]);
                assert!(
                    g == w || (g - w).abs() <= 1e-12 * w.abs() || (g.is_nan() && w.is_nan()),
                    "branch {b}: kernel {g:e}, runtime {w:e}"
                );
            }
        }
    }
}

/// The `ik_tracked` kernel (running error bound) equals the runtime's
/// `inverse_tracked_raw`: joints and status, and the bound to rounding; and its status
/// accepts every branch `ik` accepts here (random, well-conditioned targets).
#[test]
fn ik_tracked_kernel_matches_the_runtime() {
    use hmd_codegen::{abi::KernelKind, kernel};
    use hmd_runtime::{Chain3C, DualTensor, Status};
    let mut rng = Rng::new(0x7ac4ed);
    let lines = random_lines(&mut rng);
    let chain = Chain3C::new(lines).unwrap();
    let mut valid = 0;
    for axes in [Axes::Constant(lines), Axes::Runtime] {
        let tracked = kernel(KernelKind::IkTracked, &spec(3, axes)).unwrap();
        let ik = kernel(KernelKind::Ik, &spec(3, axes)).unwrap();
        let a = axes_flat(&lines);
        for case in 0..5 {
            let joints = random_joints(&mut rng, 4);
            let target = runtime_fk(&lines, 3, &joints);
            let mut inputs: Vec<&[f64]> = if axes == Axes::Runtime {
                vec![&a]
            } else {
                vec![]
            };
            inputs.push(&target);
            let got = tracked.eval(&inputs).unwrap();
            let plain = ik.eval(&inputs).unwrap();
            let tensor = DualTensor::<f64, 4>::from_flat(&target).unwrap();
            let want = chain.inverse_tracked_raw(&tensor);
            let mut want_joints = Vec::new();
            for b in &want.joints {
                for h in b {
                    want_joints.extend_from_slice(&h.re.c);
                    want_joints.extend_from_slice(&h.du.c);
                }
            }
            let what = format!("case {case}, {axes:?}");
            assert_close(&what, &got[0], &want_joints, 1e-13, 4);
            assert_close(&what, &got[0], &plain[0], 1e-13, 4);
            assert_eq!(got[1], want.status.to_vec(), "{what}: status");
            for b in 0..2 {
                let (g, w) = (got[2][b], want.error[b]);
                assert!(
                    g == w || (g - w).abs() <= 1e-12 * w.abs(),
                    "{what}: branch {b}: kernel {g:e}, runtime {w:e}"
                );
                let plain_valid = Status(plain[1][b] as u32).is_valid();
                let tracked_valid = Status(got[1][b] as u32).is_valid();
                assert!(!plain_valid || tracked_valid, "{what}: branch {b}");
                valid += tracked_valid as usize;
            }
        }
    }
    assert!(valid > 0, "no valid branch: the comparison proves nothing");
}
