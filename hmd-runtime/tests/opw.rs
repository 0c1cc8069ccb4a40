//! OPW arms (`OpwArm`) on four published arms: forward kinematics against the paper's
//! closed-form forward map written here (order 0) and its finite differences (orders
//! 1-3); round trips FK -> IK at orders 0-8 over random joint jets, the generating
//! joints recovered in the slot predicted from the geometry; joint rates at order 3
//! against finite differences of order-0 solutions; status near the wrist, shoulder and
//! elbow singularities; bad parameters and bad targets.
//!
//! Parameters (metres, radians) as published with the OPW paper (Brandstötter et al.
//! 2014) and in rs-opw-kinematics: KUKA KR6 R700 sixx, ABB IRB 2400/10, Fanuc
//! R-2000iB/200R, Stäubli TX40 (the one with a lateral offset b).

mod common;
mod opw_common;

use common::{angle_diff, Rng};
use core::f64::consts::PI;
use hmd_runtime::{
    opw_min_conditioning, DualTensor, Hmd, HyperState, Multidual, OpwArm, OpwConditioning,
    OpwError, OpwIkError, OpwParameter, OpwParameters, Status, OPW_ACCURACY, OPW_ERROR_GAIN,
};
use opw_common::*;

// ---------------------------------------------------------------------------------------

#[test]
fn forward_matches_the_papers_formula() {
    let mut rng = Rng::new(0x0F0);
    for r in published() {
        let arm = arm(&r);
        for _ in 0..200 {
            let j: [f64; 6] = core::array::from_fn(|_| rng.uniform(-PI, PI));
            let h = arm.forward(&j.map(Hmd::<f64, 1>::constant));
            let g = h.pose_derivatives()[0];
            let (rot, pos) = paper_fk(&r, &j);
            for i in 0..3 {
                for k in 0..3 {
                    assert!((g[(i, k)] - rot[i][k]).abs() < 1e-13, "{}: R {j:?}", r.name);
                }
                assert!((g[(i, 3)] - pos[i]).abs() < 1e-13, "{}: p {j:?}", r.name);
            }
        }
    }
}

/// Derivatives 1..=3 of `g` at 0: central differences with one Richardson step.
fn fd3(g: impl Fn(f64) -> f64) -> [f64; 3] {
    let d1 = |h: f64| (g(h) - g(-h)) / (2.0 * h);
    let d2 = |h: f64| (g(h) - 2.0 * g(0.0) + g(-h)) / (h * h);
    let d3 = |h: f64| (g(2.0 * h) - 2.0 * g(h) + 2.0 * g(-h) - g(-2.0 * h)) / (2.0 * h * h * h);
    let rich = |d: &dyn Fn(f64) -> f64, h: f64| (4.0 * d(h / 2.0) - d(h)) / 3.0;
    [rich(&d1, 2e-3), rich(&d2, 1e-2), rich(&d3, 1e-2)]
}

fn poly(c: &[f64; 4], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ck| acc * t + ck)
}

#[test]
fn forward_derivatives_match_finite_differences() {
    let mut rng = Rng::new(0x0F1);
    for r in published() {
        let arm = arm(&r);
        for case in 0..20 {
            let q = random_model::<4>(&mut rng, 0.5);
            let joints = joint_jets(&r, &q);
            let g = arm.forward(&joints).pose_derivatives();
            let joint_at =
                |t: f64| -> [f64; 6] { joints_of(&r, &core::array::from_fn(|i| poly(&q[i], t))) };
            for row in 0..3 {
                for col in 0..4 {
                    let entry = |t: f64| {
                        let (rot, pos) = paper_fk(&r, &joint_at(t));
                        if col < 3 {
                            rot[row][col]
                        } else {
                            pos[row]
                        }
                    };
                    let fd = fd3(entry);
                    for k in 1..4 {
                        let e = (g[k][(row, col)] - fd[k - 1]).abs();
                        assert!(
                            e < 1e-6 * g[k][(row, col)].abs().max(1.0),
                            "{} case {case}: g^({k})[{row}][{col}] = {} vs {}",
                            r.name,
                            g[k][(row, col)],
                            fd[k - 1]
                        );
                    }
                }
            }
        }
    }
}

/// Round trips at order K - 1. Returns (cases, generating branch valid).
fn round_trip<const K: usize>(cases: usize, seed: u64) -> (usize, usize) {
    let mut rng = Rng::new(seed);
    let (mut total, mut valid) = (0, 0);
    for r in published() {
        let arm = arm(&r);
        for case in 0..cases {
            let q = random_model::<K>(&mut rng, 0.5);
            let truth = joint_jets(&r, &q);
            let target = HyperState::from_tensor(arm.forward_tensor(&truth)).unwrap();
            let sol = arm.inverse(&target);
            let slot = expected_slot(&r, &q.map(|c| c[0]));
            let what = format!(
                "{} order {} case {case} slot {slot}: q = {q:?}",
                r.name,
                K - 1
            );
            let b = &sol.branches[slot];
            // The generating configuration is reachable.
            assert!(b.status.contains(Status::REACHABLE), "{what}: {}", b.status);
            total += 1;
            if b.status.is_valid() {
                valid += 1;
                let e = joint_error(&b.joints, &truth);
                assert!(e <= 1e-9, "{what}: joint error {e:e}");
            } else {
                // Invalid only for a reason the conditioning shows.
                let m = arm.conditioning(&target)[slot];
                let thr = opw_min_conditioning(K - 1);
                assert!(
                    m.arm <= thr || m.arm * m.wrist <= thr,
                    "{what}: {} {m:?}",
                    b.status
                );
            }
            let s = tensor_scale(target.tensor());
            for (i, br) in sol.branches.iter().enumerate() {
                if br.status.is_valid() {
                    assert!(
                        br.fk_residual <= 1e-9 * s,
                        "{what}: branch {i} residual {:e}",
                        br.fk_residual
                    );
                }
            }
        }
    }
    (total, valid)
}

macro_rules! round_trips {
    ($($name:ident: $k:literal, $cases:expr, $min_valid:expr;)*) => {$(
        #[test]
        fn $name() {
            let (total, valid) = round_trip::<$k>($cases, 0x0A00 + $k);
            println!("order {}: generating branch valid in {valid} of {total}", $k - 1);
            assert!(
                valid as f64 >= $min_valid * total as f64,
                "order {}: generating branch valid in only {valid} of {total}",
                $k - 1
            );
        }
    )*};
}

round_trips! {
    round_trip_order_0: 1, 150, 0.97;
    round_trip_order_1: 2, 100, 0.9;
    round_trip_order_2: 3, 80, 0.7;
    round_trip_order_3: 4, 80, 0.5;
    round_trip_order_4: 5, 40, 0.4;
    round_trip_order_5: 6, 60, 0.3;
    round_trip_order_6: 7, 40, 0.2;
    round_trip_order_7: 8, 40, 0.15;
    round_trip_order_8: 9, 60, 0.15;
}

#[test]
fn joint_rates_match_finite_differences_of_order_0_solutions() {
    let mut rng = Rng::new(0x0F3);
    for r in published() {
        let arm = arm(&r);
        let mut checked = 0;
        for case in 0..40 {
            // Analytic model-angle trajectories q_i(t) = a_i + b_i sin(w_i t + phi_i).
            let coef: [[f64; 4]; 6] = core::array::from_fn(|_| {
                [
                    rng.uniform(-PI, PI),
                    rng.uniform(0.1, 0.6),
                    rng.uniform(0.5, 2.0),
                    rng.uniform(-PI, PI),
                ]
            });
            let q_at = |t: f64| -> [f64; 6] {
                core::array::from_fn(|i| {
                    coef[i][0] + coef[i][1] * (coef[i][2] * t + coef[i][3]).sin()
                })
            };
            let target = HyperState::<4>::from_time_function(0.0, |t| {
                let joints: [Hmd<f64, 4>; 6] = core::array::from_fn(|i| {
                    let s = f64::from(r.signs[i]);
                    let x = (t.scale(coef[i][2]) + Hmd::constant(coef[i][3])).sin();
                    (x.scale(coef[i][1]) + Hmd::constant(coef[i][0] + r.offsets[i])).scale(s)
                });
                arm.forward_tensor(&joints)
            })
            .unwrap();
            let slot = expected_slot(&r, &q_at(0.0));
            let b = arm.inverse(&target).branches[slot];
            if !b.status.is_valid() {
                continue;
            }
            checked += 1;
            // Order-0 solves of the same slot, each instant solved once for all joints.
            let cache = std::cell::RefCell::new(std::collections::HashMap::new());
            let order0 = |t: f64| {
                *cache.borrow_mut().entry(t.to_bits()).or_insert_with(|| {
                    let j = joints_of(&r, &q_at(t)).map(Hmd::<f64, 1>::constant);
                    let raw = arm.inverse_raw(&arm.forward_tensor(&j));
                    raw.joints[slot]
                })
            };
            for j in 0..6 {
                let a0 = b.joints[j].re.c[0];
                // Unwrapped relative to the order-3 solution's angle.
                let fd = fd3(|t| a0 + angle_diff(order0(t)[j].re.c[0], a0));
                let exact = b.joints[j].re.derivatives();
                for (k, tol) in [(1, 1e-8), (2, 1e-7), (3, 1e-6)] {
                    let e = (exact[k] - fd[k - 1]).abs();
                    assert!(
                        e <= tol * exact[k].abs().max(1.0),
                        "{} case {case} joint {}: derivative {k}: {} vs finite difference {}",
                        r.name,
                        j + 1,
                        exact[k],
                        fd[k - 1]
                    );
                }
            }
        }
        assert!(checked >= 15, "{}: only {checked} of 40 valid", r.name);
    }
}

/// Solves FK(joints) and returns (slot, its status, its joint error, conditioning).
fn probe<const K: usize>(r: &Published, q: [f64; 6], seed: u64) -> (Status, f64, f64, f64) {
    let mut rng = Rng::new(seed);
    let mut m = random_model::<K>(&mut rng, 0.5);
    for i in 0..6 {
        m[i][0] = q[i];
    }
    let arm = arm(r);
    let truth = joint_jets(r, &m);
    let target = HyperState::from_tensor(arm.forward_tensor(&truth)).unwrap();
    let slot = expected_slot(r, &q);
    let b = arm.inverse(&target).branches[slot];
    let c = arm.conditioning(&target)[slot];
    (b.status, joint_error(&b.joints, &truth), c.arm, c.wrist)
}

/// Approaches a singularity along `q(delta)`; checks the status changes as documented:
/// valid far away, not valid close, and valid only when accurate. Returns whether an
/// invalid branch was also inaccurate (the flag caught a real loss).
fn approach<const K: usize>(
    r: &Published,
    far: f64,
    q_of: impl Fn(f64) -> [f64; 6],
    bit: Status,
    what: &str,
) -> bool {
    let mut caught = false;
    for (i, delta) in [far, 1e-1, 1e-2, 1e-3, 1e-4, 1e-6, 1e-8, 1e-10, 0.0]
        .into_iter()
        .enumerate()
    {
        let q = q_of(delta);
        let (status, err, arm_m, wrist_m) = probe::<K>(r, q, 0x51 + i as u64);
        let m = if bit == Status::NONDEGENERATE {
            wrist_m * arm_m
        } else {
            arm_m
        };
        let thr = opw_min_conditioning(K - 1);
        let w = format!(
            "{} {what} order {}, delta {delta:e}: {status}, m {m:e}, error {err:e}",
            r.name,
            K - 1
        );
        if delta == far {
            assert!(status.is_valid(), "{w}");
        }
        if m <= thr || delta <= 1e-8 {
            assert!(!status.contains(bit), "{w}");
        }
        let expected = if bit == Status::NONDEGENERATE {
            OpwIkError::Degenerate
        } else {
            OpwIkError::Singular
        };
        if status.contains(Status::REACHABLE) && !status.contains(bit) {
            let b = hmd_runtime::OpwBranch::<K> {
                joints: [Hmd::zero(); 6],
                status,
                error_estimate: f64::INFINITY,
                fk_residual: 0.0,
            };
            if bit == Status::NONDEGENERATE && !status.contains(Status::REGULAR) {
                assert_eq!(b.check(), Err(OpwIkError::Singular), "{w}");
            } else {
                assert_eq!(b.check(), Err(expected), "{w}");
            }
        }
        if status.is_valid() {
            assert!(err <= 1e-9, "{w}");
        } else if err > 1e-9 {
            caught = true;
        }
    }
    caught
}

#[test]
fn wrist_singularity_is_flagged() {
    let r = &published()[0];
    let base = [0.4, 0.3, 0.9, 0.7, 0.0, -0.5];
    let q_of = |d: f64| {
        let mut q = base;
        q[4] = d;
        q
    };
    approach::<1>(r, 1.0, q_of, Status::NONDEGENERATE, "q5 -> 0");
    let c3 = approach::<4>(r, 1.0, q_of, Status::NONDEGENERATE, "q5 -> 0");
    let c6 = approach::<7>(r, 1.0, q_of, Status::NONDEGENERATE, "q5 -> 0");
    assert!(c3 && c6, "the rule should reject some inaccurate branches");
}

#[test]
fn shoulder_singularity_is_flagged() {
    // The wrist centre at distance delta * reach from the joint-1 axis (in the arm frame;
    // for the TX40 the axis is offset by b), reach = |a1| + c2 + k:
    // q3 from sin(q2 + q3 + psi3) = (delta reach - a1 - c2 sin q2) / k.
    for r in [&published()[1], &published()[3]] {
        let p = r.p;
        let (psi3, k) = (p.a2.atan2(p.c3), p.a2.hypot(p.c3));
        let (q2, reach): (f64, f64) = (1.2, p.a1.abs() + p.c2 + k);
        let q_of = |d: f64| {
            let s = (d * reach - p.a1 - p.c2 * q2.sin()) / k;
            [0.2, q2, s.asin() - q2 - psi3, 0.6, 1.5, -0.4]
        };
        approach::<1>(r, 0.6, q_of, Status::REGULAR, "shoulder");
        approach::<4>(r, 0.6, q_of, Status::REGULAR, "shoulder");
        approach::<7>(r, 0.6, q_of, Status::REGULAR, "shoulder");
    }
}

#[test]
fn elbow_singularity_is_flagged() {
    // Stretched elbow: q3 + psi3 -> 0.
    for r in &published()[..3] {
        let psi3 = r.p.a2.atan2(r.p.c3);
        let q_of = |d: f64| [0.2, 0.3, d - psi3, 0.6, 1.5, -0.4];
        approach::<1>(r, 1.0, q_of, Status::REGULAR, "elbow");
        approach::<4>(r, 1.0, q_of, Status::REGULAR, "elbow");
        approach::<7>(r, 1.0, q_of, Status::REGULAR, "elbow");
    }
}

#[test]
fn bad_parameters_are_errors() {
    let good = published()[0].p;
    let mk = |f: &dyn Fn(&mut OpwParameters<f64>)| {
        let mut p = good;
        f(&mut p);
        OpwArm::new(p, [0.0; 6], [1; 6])
    };
    assert_eq!(
        mk(&|p| p.a1 = f64::NAN).unwrap_err(),
        OpwError::NotFinite {
            parameter: OpwParameter::A1
        }
    );
    let e = mk(&|p| p.c4 = f64::INFINITY).unwrap_err();
    assert!(e.to_string().contains("c4 is not finite"), "{e}");
    let e = mk(&|p| p.c2 = 0.0).unwrap_err();
    assert!(
        matches!(e, OpwError::NonPositiveC2 { c2, .. } if c2 == 0.0),
        "{e:?}"
    );
    assert!(e.to_string().contains("c2 = 0"), "{e}");
    assert!(matches!(
        mk(&|p| p.c2 = -0.3),
        Err(OpwError::NonPositiveC2 { .. })
    ));
    let e = mk(&|p| {
        p.a2 = 0.0;
        p.c3 = 0.0
    })
    .unwrap_err();
    assert!(matches!(e, OpwError::ZeroForearm { .. }), "{e:?}");
    assert!(e.to_string().contains("joint 3 to the wrist centre"), "{e}");
    let e = OpwArm::new(good, [0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0], [1; 6]).unwrap_err();
    assert_eq!(
        e,
        OpwError::NotFinite {
            parameter: OpwParameter::Offset(3)
        }
    );
    assert!(e.to_string().contains("offset of joint 3"), "{e}");
    let e = OpwArm::new(good, [0.0; 6], [1, 1, 1, 1, 0, 1]).unwrap_err();
    assert_eq!(e, OpwError::BadSignCorrection { joint: 5, value: 0 });
    assert!(e.to_string().contains("joint 5 is 0"), "{e}");
    // Offsets are wrapped into (-pi, pi]: the same arm.
    let a = OpwArm::new(
        good,
        [2.0 * PI + 0.5, 0.0, 0.0, 0.0, 0.0, -3.0 * PI],
        [1; 6],
    )
    .unwrap();
    assert!((a.offsets()[0] - 0.5).abs() < 1e-12 && (a.offsets()[5] - PI).abs() < 1e-12);
}

#[test]
fn bad_targets_do_not_panic() {
    let r = &published()[2];
    let arm = arm(r);
    // Far out of reach: no branch reachable, nothing valid.
    let far = HyperState::<4>::from_pose(&hmd_runtime::nalgebra::Isometry3::translation(
        10.0, 0.0, 1.0,
    ));
    let sol = arm.inverse(&far);
    for b in &sol.branches {
        assert!(!b.status.contains(Status::REACHABLE), "{}", b.status);
    }
    assert_eq!(sol.valid().count(), 0);
    // No solution there: the error estimate is infinite.
    assert!(sol
        .branches
        .iter()
        .all(|b| b.error_estimate == f64::INFINITY));
    let e = sol.branches[0].check().unwrap_err();
    assert_eq!(e, OpwIkError::Unreachable);
    assert!(e.to_string().contains("wrist centre"), "{e}");
    // A NaN target through the raw kernel: no branch finite.
    let mut t = arm.forward_tensor(&[Hmd::<f64, 3>::constant(0.3); 6]);
    t.0[1][2].re.c[1] = f64::NAN;
    let (_, status) = arm.inverse_kernel(&t);
    for s in status {
        assert_eq!(s & Status::FINITE.0, 0, "{s}");
    }
    // NaN in the translation: no conditioning bit is set from a NaN measure either.
    let mut t = arm.forward_tensor(&[Hmd::<f64, 3>::constant(0.3); 6]);
    t.0[0][1].du.c[0] = f64::NAN;
    let (_, status) = arm.inverse_kernel(&t);
    for s in status {
        assert_eq!(s & (Status::REGULAR.0 | Status::FINITE.0), 0, "{s}");
    }
    // Exactly at the wrist singularity and on the joint-1 axis at once.
    let p = r.p;
    let k = p.a2.hypot(p.c3);
    let q3 = (-(p.a1 + p.c2 * 0.3f64.sin()) / k).asin() - 0.3 - p.a2.atan2(p.c3);
    let j = joints_of(r, &[0.0, 0.3, q3, 0.0, 0.0, 0.0]).map(Hmd::<f64, 4>::constant);
    let sol = arm.inverse(&arm.forward(&j));
    assert_eq!(sol.valid().count(), 0);
    for b in &sol.branches {
        assert!(b.error_estimate > OPW_ACCURACY, "{b:?}");
    }
}

/// `OpwConditioning::error_estimate` against the documented rule `50 eps / m^(n+1)`,
/// `m = min(arm, arm wrist)`, written out here; at the threshold `opw_min_conditioning`
/// it is above OPW_ACCURACY exactly where the status rule (`threshold < m`) fails; 0 and
/// NaN measures give infinity.
#[test]
fn error_estimate_is_the_status_rule_as_a_number() {
    let c = |arm: f64, wrist: f64| OpwConditioning { arm, wrist };
    for n in 0..=10 {
        for (arm, wrist) in [
            (1.0f64, 1.0f64),
            (0.5, 0.9),
            (0.3, 0.01),
            (1e-3, 0.7),
            (0.9, 1.0 + 1e-15),
        ] {
            let m = arm.min(arm * wrist);
            let rule = OPW_ERROR_GAIN * f64::EPSILON / m.powi(n as i32 + 1);
            let e = c(arm, wrist).error_estimate(n);
            assert!(
                (e - rule).abs() <= 1e-12 * rule,
                "order {n}: {e:e} vs {rule:e}"
            );
        }
        let t = opw_min_conditioning(n);
        // The doubles next to t (t > 0), t itself, and t +- a relative 1e-9.
        for m in [
            f64::from_bits(t.to_bits() - 1),
            t,
            f64::from_bits(t.to_bits() + 1),
            t * (1.0 + 1e-9),
            t * (1.0 - 1e-9),
        ] {
            let e = c(m, 1.0).error_estimate(n);
            assert_eq!(
                e <= OPW_ACCURACY,
                t < m,
                "order {n}: m {m:e} estimate {e:e}"
            );
            let e = c(1.0, m).error_estimate(n);
            assert_eq!(
                e <= OPW_ACCURACY,
                t < m,
                "order {n}: wrist {m:e} estimate {e:e}"
            );
        }
        for (arm, wrist) in [
            (0.0, 1.0),
            (1.0, 0.0),
            (f64::NAN, 1.0),
            (1.0, f64::NAN),
            (-0.0, 1.0),
            (f64::INFINITY, 1.0),
            (1.0, f64::INFINITY),
            (-1.0, -1.0),
        ] {
            assert_eq!(
                c(arm, wrist).error_estimate(n),
                f64::INFINITY,
                "{arm} {wrist}"
            );
        }
    }
}

/// `OpwArm::error_estimates_raw` (what the compiled `ik_error` kernels trace) against
/// `OpwArm::inverse`'s estimates, at random joints, near the wrist and elbow
/// singularities and at any shoulder angle, for the four published arms, orders 0 to 8: bit for bit on every FINITE
/// slot, and never at most OPW_ACCURACY on the others; infinite on every slot of a target
/// with a non-finite coefficient.
fn raw_estimates_sweep<const K: usize>(cases: usize, seed: u64) -> [usize; 3] {
    let mut rng = Rng::new(seed);
    // Slots: valid, not valid with a finite raw estimate, with an infinite one.
    let mut seen = [0; 3];
    for r in published() {
        let arm = arm(&r);
        let psi3 = r.p.a2.atan2(r.p.c3);
        for case in 0..cases {
            let mut q = random_model::<K>(&mut rng, 0.5);
            let d = 10f64.powf(-rng.uniform(0.0, 8.0));
            match case % 4 {
                0 => {}
                1 => q[4][0] = d,
                2 => q[2][0] = d - psi3,
                // Any shoulder angle (arm poses far from the random ones' range).
                _ => q[1][0] = rng.uniform(-PI, PI),
            }
            let target = arm.forward_tensor(&joint_jets(&r, &q));
            let raw = arm.error_estimates_raw(&target);
            let sol = arm.inverse(&HyperState::from_tensor(target).unwrap());
            for (slot, b) in sol.branches.iter().enumerate() {
                let w = format!("{} order {} case {case} slot {slot}", r.name, K - 1);
                if b.status.contains(Status::FINITE) {
                    assert_eq!(
                        raw[slot].to_bits(),
                        b.error_estimate.to_bits(),
                        "{w}: {:e} vs {:e}",
                        raw[slot],
                        b.error_estimate
                    );
                } else {
                    assert!(
                        raw[slot].is_nan() || raw[slot] > OPW_ACCURACY,
                        "{w}: {:e}",
                        raw[slot]
                    );
                }
                seen[if b.status.is_valid() {
                    0
                } else if raw[slot].is_finite() {
                    1
                } else {
                    2
                }] += 1;
                assert_eq!(b.error_estimate <= OPW_ACCURACY, b.status.is_valid(), "{w}");
            }
            // A NaN or an infinity in any coefficient, or coefficients whose sum
            // overflows: no finite estimate.
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX] {
                let mut t = target;
                let (i, j) = (case % 3, (case / 3) % 3);
                let k = case % K;
                if bad == f64::MAX {
                    t.0[i][j].re.c[k] = bad;
                    t.0[(i + 1) % 3][j].re.c[k] = bad;
                } else if case % 2 == 0 {
                    t.0[i][j].re.c[k] = bad;
                } else {
                    t.0[i][j].du.c[k] = bad;
                }
                let raw = arm.error_estimates_raw(&t);
                assert!(
                    raw.iter().all(|e| *e == f64::INFINITY),
                    "{} order {} case {case}: {bad} at ({i}, {j}, {k}): {raw:?}",
                    r.name,
                    K - 1
                );
            }
        }
    }
    seen
}

#[test]
fn raw_error_estimates_are_the_inverses() {
    for (n, seen) in [
        (0, raw_estimates_sweep::<1>(100, 0xE0)),
        (1, raw_estimates_sweep::<2>(100, 0xE1)),
        (3, raw_estimates_sweep::<4>(100, 0xE3)),
        (6, raw_estimates_sweep::<7>(60, 0xE6)),
        (8, raw_estimates_sweep::<9>(60, 0xE8)),
    ] {
        println!("order {n}: valid, inaccurate, infinite slots: {seen:?}");
        // Every kind of estimate was met: valid slots, finite estimates above the
        // accuracy (near the singularities) and infinite ones (unreachable slots).
        assert!(seen.iter().all(|&c| c > 10), "order {n}: {seen:?}");
    }
}

#[test]
fn every_valid_slot_is_a_distinct_configuration() {
    // At a generic pose all 8 slots are valid and distinct, and each sits in its
    // documented slot (the geometry of its own model angles).
    let mut rng = Rng::new(0x0F7);
    for r in published() {
        let arm = arm(&r);
        let mut full = 0;
        for _ in 0..40 {
            let q: [f64; 6] = core::array::from_fn(|_| rng.uniform(-PI, PI));
            let target = arm.forward(&joints_of(&r, &q).map(Hmd::<f64, 1>::constant));
            let sol = arm.inverse(&target);
            if sol.valid().count() == 8 {
                full += 1;
            }
            for (slot, b) in sol.branches.iter().enumerate() {
                if b.status.is_valid() {
                    let got = model(&r, &b.joints.map(|j| j.re.c[0]));
                    assert_eq!(expected_slot(&r, &got), slot, "{}: {got:?}", r.name);
                }
            }
        }
        assert!(full >= 5, "{}: {full} poses with 8 valid slots", r.name);
    }
}

/// `OpwArm<f32>` (built with `new_unchecked`) against the f64 arm on the same rounded
/// parameters and targets, at random joints and near the wrist and elbow singularities:
/// the f32 status rule is the f64 one with f32's epsilon against `VALID_TOL_F32`, so a
/// branch valid in f32 is valid in f64 (a looser threshold) and within `VALID_TOL_F32`
/// (relative to max(1, |value|)) of it. (With f64's thresholds the f32 arm reported
/// valid branches off by 5e-3.)
fn f32_sweep<const K: usize>(cases: usize, seed: u64) -> (usize, usize, f64) {
    let mut rng = Rng::new(seed);
    let (mut branches, mut valid, mut worst) = (0, 0, 0.0f64);
    for r in published() {
        let p = r.p;
        let p32 = OpwParameters {
            a1: p.a1 as f32,
            a2: p.a2 as f32,
            b: p.b as f32,
            c1: p.c1 as f32,
            c2: p.c2 as f32,
            c3: p.c3 as f32,
            c4: p.c4 as f32,
        };
        let a32 = OpwArm::new_unchecked(p32, r.offsets.map(|o| o as f32), r.signs.map(f32::from));
        // The reference: the same arm in f64, on the f32 values.
        let p64 = OpwParameters {
            a1: f64::from(p32.a1),
            a2: f64::from(p32.a2),
            b: f64::from(p32.b),
            c1: f64::from(p32.c1),
            c2: f64::from(p32.c2),
            c3: f64::from(p32.c3),
            c4: f64::from(p32.c4),
        };
        let offsets = r.offsets.map(|o| f64::from(o as f32));
        let a64 = OpwArm::new(p64, offsets, r.signs).unwrap();
        let psi3 = p.a2.atan2(p.c3);
        for case in 0..cases {
            let mut q = random_model::<K>(&mut rng, 0.5);
            let d = 10f64.powf(-rng.uniform(0.0, 4.0));
            match case % 3 {
                0 => {}
                1 => q[4][0] = d,
                _ => q[2][0] = d - psi3,
            }
            let t64 = arm(&r).forward_tensor(&joint_jets(&r, &q));
            let t32 = DualTensor(t64.0.map(|row| {
                row.map(|x| {
                    Hmd::new(
                        Multidual::from_coefficients(x.re.c.map(|v| v as f32)),
                        Multidual::from_coefficients(x.du.c.map(|v| v as f32)),
                    )
                })
            }));
            let t64 = DualTensor(t32.0.map(|row| {
                row.map(|x| {
                    Hmd::new(
                        Multidual::from_coefficients(x.re.c.map(f64::from)),
                        Multidual::from_coefficients(x.du.c.map(f64::from)),
                    )
                })
            }));
            let (s64, s32) = (a64.inverse_raw(&t64), a32.inverse_raw(&t32));
            // The f32 error estimate is the f32 status rule as a number: at most
            // VALID_TOL_F32 (in f32) exactly on the valid slots among the FINITE ones.
            let e32 = a32.error_estimates_raw(&t32);
            for (slot, (e, st)) in e32.iter().zip(&s32.status).enumerate() {
                if *st as u32 & Status::FINITE.0 != 0 {
                    assert_eq!(
                        *e <= hmd_runtime::VALID_TOL_F32 as f32,
                        *st == 15.0,
                        "{} order {} slot {slot}: f32 estimate {e:e}, status {st}",
                        r.name,
                        K - 1,
                    );
                }
            }
            for slot in 0..8 {
                branches += 1;
                if s32.status[slot] != 15.0 {
                    continue;
                }
                valid += 1;
                assert_eq!(
                    s64.status[slot], 15.0,
                    "{} slot {slot}: valid in f32 only",
                    r.name
                );
                for (x, y) in s64.joints[slot].iter().zip(&s32.joints[slot]) {
                    for k in 0..K {
                        let d = if k == 0 {
                            angle_diff(x.re.c[0], f64::from(y.re.c[0]))
                        } else {
                            (x.re.c[k] - f64::from(y.re.c[k])) / x.re.c[k].abs().max(1.0)
                        };
                        worst = worst.max(d.abs());
                        assert!(
                            d.abs() <= hmd_runtime::VALID_TOL_F32,
                            "{} order {} slot {slot}: {x:?} vs {y:?}",
                            r.name,
                            K - 1
                        );
                    }
                }
            }
        }
    }
    (branches, valid, worst)
}

#[test]
fn f32_valid_branches_are_within_the_f32_tolerance() {
    for (n, (branches, valid, worst)) in [
        (0, f32_sweep::<1>(150, 0x320)),
        (1, f32_sweep::<2>(150, 0x321)),
        (3, f32_sweep::<4>(150, 0x323)),
    ] {
        println!("order {n}: {valid} of {branches} branches valid in f32, worst {worst:.2e}");
        // Half the slots of a random target are reachable; most of those are valid at
        // low orders, fewer at order 3 (f32's threshold there is 0.28).
        assert!(valid * 10 > branches, "order {n}: {valid} of {branches}");
    }
}

/// The paper's inverse (Brandstötter et al. 2014, Sec. 3) in plain f64, written here
/// with its arc cosines and per-branch atan2 (a different formulation from the crate's):
/// the 8 model-angle solutions, unordered.
fn paper_ik(r: &Published, rot: &M3, pos: &[f64; 3]) -> Vec<[f64; 6]> {
    let p = &r.p;
    let c = [0, 1, 2].map(|i| pos[i] - p.c4 * rot[i][2]);
    let nx1 = (c[0] * c[0] + c[1] * c[1] - p.b * p.b).sqrt() - p.a1;
    let (t1, t2) = (c[1].atan2(c[0]), p.b.atan2(nx1 + p.a1));
    let (th1_i, th1_ii) = (t1 - t2, t1 + t2 - PI);
    let v = c[2] - p.c1;
    let s1_2 = nx1 * nx1 + v * v;
    let s2_2 = (nx1 + 2.0 * p.a1).powi(2) + v * v;
    let k2 = p.a2 * p.a2 + p.c3 * p.c3;
    let c22 = p.c2 * p.c2;
    let g1 = ((s1_2 + c22 - k2) / (2.0 * s1_2.sqrt() * p.c2)).acos();
    let g2 = ((s2_2 + c22 - k2) / (2.0 * s2_2.sqrt() * p.c2)).acos();
    let (f1, f2) = (nx1.atan2(v), (nx1 + 2.0 * p.a1).atan2(v));
    let e1 = ((s1_2 - c22 - k2) / (2.0 * p.c2 * k2.sqrt())).acos();
    let e2 = ((s2_2 - c22 - k2) / (2.0 * p.c2 * k2.sqrt())).acos();
    let psi3 = p.a2.atan2(p.c3);
    let arms = [
        (th1_i, f1 - g1, e1 - psi3),
        (th1_i, f1 + g1, -e1 - psi3),
        (th1_ii, -g2 - f2, e2 - psi3),
        (th1_ii, g2 - f2, -e2 - psi3),
    ];
    let mut out = Vec::new();
    for (q1, q2, q3) in arms {
        let (s1, c1) = q1.sin_cos();
        let (s23, c23) = (q2 + q3).sin_cos();
        let m = rot[0][2] * s23 * c1 + rot[1][2] * s23 * s1 + rot[2][2] * c23;
        let q4 = (rot[1][2] * c1 - rot[0][2] * s1)
            .atan2(rot[0][2] * c23 * c1 + rot[1][2] * c23 * s1 - rot[2][2] * s23);
        let q5 = (1.0 - m * m).sqrt().atan2(m);
        let q6 = (rot[0][1] * s23 * c1 + rot[1][1] * s23 * s1 + rot[2][1] * c23)
            .atan2(-rot[0][0] * s23 * c1 - rot[1][0] * s23 * s1 - rot[2][0] * c23);
        out.push([q1, q2, q3, q4, q5, q6]);
        out.push([q1, q2, q3, q4 + PI, -q5, q6 - PI]);
    }
    out
}

#[test]
fn order_0_solutions_match_the_papers_inverse_as_sets() {
    let mut rng = Rng::new(0x0F9);
    for r in published() {
        let arm = arm(&r);
        let mut compared = 0;
        for case in 0..300 {
            let q: [f64; 6] = core::array::from_fn(|_| rng.uniform(-PI, PI));
            let j = joints_of(&r, &q);
            let (rot, pos) = paper_fk(&r, &j);
            let reference = paper_ik(&r, &rot, &pos);
            let target = arm.forward(&j.map(Hmd::<f64, 1>::constant));
            let sol = arm.inverse(&target);
            for b in sol.valid() {
                let got = model(&r, &b.joints.map(|x| x.re.c[0]));
                let close = |s: &[f64; 6]| (0..6).all(|i| angle_diff(s[i], got[i]).abs() < 1e-9);
                assert!(
                    reference.iter().any(close),
                    "{} case {case}: valid branch {got:?} not among the paper's {reference:?}",
                    r.name
                );
                compared += 1;
            }
            // Every finite reference solution with FK reproducing the pose at a
            // well-conditioned configuration appears among the valid branches.
            if sol.valid().count() == 8 {
                for s in &reference {
                    let (r2, p2) = paper_fk(&r, &joints_of(&r, s));
                    let ok = (0..3).all(|i| {
                        (p2[i] - pos[i]).abs() < 1e-9
                            && (0..3).all(|k| (r2[i][k] - rot[i][k]).abs() < 1e-9)
                    });
                    assert!(
                        ok,
                        "{} case {case}: paper solution {s:?} does not reproduce the pose",
                        r.name
                    );
                    let found = sol.valid().any(|b| {
                        let got = model(&r, &b.joints.map(|x| x.re.c[0]));
                        (0..6).all(|i| angle_diff(s[i], got[i]).abs() < 1e-9)
                    });
                    assert!(
                        found,
                        "{} case {case}: paper solution {s:?} missing",
                        r.name
                    );
                }
            }
        }
        assert!(
            compared > 1000,
            "{}: only {compared} branches compared",
            r.name
        );
    }
}

#[test]
fn flat_angle_layout() {
    let r = &published()[0];
    let arm = arm(r);
    let j = [0.3, -0.2, 0.5, 0.1, 0.9, -0.4]
        .map(|a| Hmd::<f64, 2>::from_coefficients([a, 0.1], [0.0; 2]));
    let raw = arm.inverse_raw(&arm.forward_tensor(&j));
    let mut flat = [0.0; 96];
    raw.angles_to_flat(&mut flat).unwrap();
    for slot in 0..8 {
        for joint in 0..6 {
            for k in 0..2 {
                assert_eq!(
                    flat[(slot * 6 + joint) * 2 + k].to_bits(),
                    raw.joints[slot][joint].re.c[k].to_bits()
                );
            }
        }
    }
    let e = raw.angles_to_flat(&mut [0.0; 95]).unwrap_err();
    assert_eq!((e.expected, e.found), (96, 95));
}

/// Offsets already in (-pi, pi] are kept bit for bit; others are wrapped into it.
#[test]
fn offsets_in_range_are_kept_exactly() {
    let good = published()[0].p;
    let offsets = [-0.1, PI, -PI, 4.0, -4.0, 7.0];
    let a = OpwArm::new(good, offsets, [1; 6]).unwrap();
    let o = a.offsets();
    assert_eq!((o[0], o[1]), (-0.1, PI));
    // -pi and the out-of-range values are wrapped: the same angle, in (-pi, pi].
    for (w, x) in o.iter().zip(offsets).skip(2) {
        assert!(*w > -PI && *w <= PI, "{x} -> {w}");
        let turns = (x - w) / (2.0 * PI);
        assert!((turns - turns.round()).abs() < 1e-12, "{x} -> {w}");
    }
}

/// Parameters that `OpwArm::new` refuses, in an arm built unchecked (as the runtime-
/// parameter kernels take them): the inverse reports no valid branch, even on the forward
/// kinematics of the same arm.
/// `opw_params_flags` (the runtime-parameter check, and the inverse's parameter flag,
/// which the kernels with runtime parameters test: no valid branch from an arm built
/// unchecked with bad parameters) against the conditions written out in plain f64 (test-kit), and
/// against `OpwArm::new` (accepts exactly the vectors with every bit set), and the
/// inverse of an unchecked arm on every vector: a valid branch only where every bit but
/// finiteness is set (no valid branch otherwise: a non-finite value makes the outputs
/// non-finite).
#[test]
fn params_flags_name_what_opw_new_refuses() {
    use hmd_runtime::{opw_params_flags, OPW_PARAMS_VALID};
    use hmd_test_kit::opw_params::{cases, expected_bits};
    let q = [0.3, -1.2, 0.7, 0.2, 0.9, -1.1];
    let joints: [Hmd<f64, 2>; 6] = q.map(|a| Hmd::from_coefficients([a, 0.1], [0.0; 2]));
    let cases = cases();
    assert!(cases.len() > 20);
    for (what, v) in cases {
        let bits = opw_params_flags(&v);
        assert_eq!(bits as u32 as f64, bits, "{what}: an integer");
        let want = expected_bits(&v);
        assert_eq!(bits as u32, want, "{what}");
        let unchecked = OpwArm::from_flat_unchecked(&v);
        let signs_i8 = unchecked.sign_corrections().map(|s| {
            if s == 1.0 {
                1
            } else if s == -1.0 {
                -1
            } else {
                0
            }
        });
        let checked = OpwArm::new(*unchecked.parameters(), *unchecked.offsets(), signs_i8);
        assert_eq!(
            checked.is_ok(),
            want == OPW_PARAMS_VALID,
            "{what}: {checked:?}"
        );
        let raw = unchecked.inverse_raw(&arm(&published()[0]).forward_tensor(&joints));
        let valid = raw
            .status
            .iter()
            .filter(|&&s| s == Status::VALID.0 as f64)
            .count();
        if want != OPW_PARAMS_VALID {
            assert_eq!(valid, 0, "{what}: a valid branch from bad parameters");
        } else if what == "KR6" {
            assert!(valid > 0, "the arm of the target has a valid branch");
        }
    }
}
