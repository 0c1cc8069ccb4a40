//! Calibration sweep of the OPW order-aware status rule: random joint jets pushed
//! towards the wrist, elbow and shoulder singularities (distance 10^-u, u uniform in
//! [0, 7]), the generating branch against the generating joints. Per order: the largest
//! `error * m^(n+1) / eps` seen (what `OPW_ERROR_GAIN` must exceed), false accepts (valid
//! but error > 1e-9: must be none, asserted) and false rejects (invalid, reachable, error
//! <= 1e-9). The same sweep checks `OpwBranch::error_estimate`: never below the error
//! against the generating joints on a reachable, finite branch (asserted), the ratio
//! error / estimate reported as quantiles (how sharp it is), and on every slot of every
//! target valid <=> REACHABLE, FINITE and estimate <= OPW_ACCURACY (asserted).
//! CI runs a bounded sample; the full table:
//! `HMD_OPW_SWEEP=2000 cargo test -p hmd-runtime --release --test opw_sweep -- --nocapture`.

mod common;
mod opw_common;

use common::Rng;
use hmd_runtime::{opw_min_conditioning, HyperState, Status, OPW_ACCURACY};
use opw_common::*;

#[derive(Default, Debug)]
struct Row {
    cases: usize,
    valid: usize,
    false_accept: usize,
    false_reject: usize,
    max_gain: f64,
    worst: String,
    /// Reachable, finite generating branches whose error exceeds the estimate.
    underestimates: usize,
    /// error / estimate of the reachable, finite generating branches (all, and those
    /// with `min(arm, arm wrist) < 0.01`).
    ratios: Vec<f64>,
    ratios_near: Vec<f64>,
    /// Slots where valid and (REACHABLE, FINITE, estimate <= OPW_ACCURACY) disagree, or an
    /// unreachable / non-finite slot has a finite estimate.
    inconsistent: usize,
}

/// `q`-quantile of sorted values.
fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn sweep<const K: usize>(cases: usize, seed: u64) -> Row {
    let n = K - 1;
    let mut row = Row::default();
    near_singular_cases::<K>(cases, seed, |arm, r, kind, q| {
        let truth = joint_jets(r, &q);
        let target = HyperState::from_tensor(arm.forward_tensor(&truth)).unwrap();
        let slot = expected_slot(r, &q.map(|c| c[0]));
        let solution = arm.inverse(&target);
        let conditioning = arm.conditioning(&target);
        for (sb, sc) in solution.branches.iter().zip(&conditioning) {
            let solvable =
                sb.status.contains(Status::REACHABLE) && sb.status.contains(Status::FINITE);
            let consistent = sb.status.is_valid()
                == (solvable && sb.error_estimate <= OPW_ACCURACY)
                && if solvable {
                    sb.error_estimate.to_bits() == sc.error_estimate(n).to_bits()
                } else {
                    sb.error_estimate == f64::INFINITY
                };
            if !consistent {
                row.inconsistent += 1;
                eprintln!("inconsistent: {} order {n}: {sb:?} {sc:?}", r.name);
            }
        }
        let b = solution.branches[slot];
        let c = conditioning[slot];
        let m = c.arm * c.wrist;
        let err = joint_error(&b.joints, &truth);
        row.cases += 1;
        if b.status.contains(Status::REACHABLE) && b.status.contains(Status::FINITE) {
            let ratio = err / b.error_estimate;
            if err.is_nan() || err > b.error_estimate {
                row.underestimates += 1;
                eprintln!(
                    "underestimate: {} order {n}: m {m:e} err {err:e} estimate {:e} q {q:?}",
                    r.name, b.error_estimate
                );
            } else {
                row.ratios.push(ratio);
                if c.arm.min(m) < 0.01 {
                    row.ratios_near.push(ratio);
                }
            }
        }
        if err.is_finite() && m > 0.0 {
            let g = err * m.powi(n as i32 + 1) / f64::EPSILON;
            if g > row.max_gain {
                row.max_gain = g;
                row.worst = format!(
                    "{} kind {} m {m:e} (arm {:e} wrist {:e}) err {err:e} {} q0 {:?} slot {slot}",
                    r.name,
                    kind,
                    c.arm,
                    c.wrist,
                    b.status,
                    q.map(|c| c[0])
                );
            }
        }
        if b.status.is_valid() {
            row.valid += 1;
            if err > OPW_ACCURACY {
                row.false_accept += 1;
                eprintln!(
                    "false accept: {} order {n}: m {m:e} err {err:e} q {q:?}",
                    r.name
                );
            }
        } else if b.status.contains(Status::REACHABLE) && err <= OPW_ACCURACY {
            row.false_reject += 1;
        }
    });
    row
}

/// Cases per arm and order: `HMD_OPW_SWEEP`, 60 in CI.
fn sweep_cases() -> usize {
    cases_from_env("HMD_OPW_SWEEP", 60)
}

#[test]
fn no_false_accepts_near_singularities() {
    let cases = sweep_cases();
    let mut rows = [
        (0, sweep::<1>(cases, 1)),
        (1, sweep::<2>(cases, 2)),
        (2, sweep::<3>(cases, 3)),
        (3, sweep::<4>(cases, 4)),
        (4, sweep::<5>(cases, 5)),
        (5, sweep::<6>(cases, 6)),
        (6, sweep::<7>(cases, 7)),
        (8, sweep::<9>(cases, 9)),
    ];
    println!("order | cases | valid | false accepts | false rejects | max err m^(n+1)/eps | m_min");
    for (n, r) in &rows {
        println!(
            "{n} | {} | {} | {} | {} | {:.3e} | {:.3e}",
            r.cases,
            r.valid,
            r.false_accept,
            r.false_reject,
            r.max_gain,
            opw_min_conditioning(*n)
        );
        println!("    worst: {}", r.worst);
    }
    println!(
        "error / error_estimate on reachable finite generating branches: order | branches | \
         underestimates | quantiles 0.5 0.9 0.99 max | near (m < 0.01): count, 0.5 0.9 max"
    );
    for (n, r) in rows.iter_mut() {
        r.ratios.sort_by(f64::total_cmp);
        r.ratios_near.sort_by(f64::total_cmp);
        let (a, b) = (&r.ratios, &r.ratios_near);
        println!(
            "{n} | {} | {} | {:.2e} {:.2e} {:.2e} {:.2e} | {}, {:.2e} {:.2e} {:.2e}",
            a.len() + r.underestimates,
            r.underestimates,
            quantile(a, 0.5),
            quantile(a, 0.9),
            quantile(a, 0.99),
            quantile(a, 1.0),
            b.len(),
            quantile(b, 0.5),
            quantile(b, 0.9),
            quantile(b, 1.0)
        );
    }
    for (n, r) in &rows {
        assert_eq!(r.false_accept, 0, "order {n}: {r:?}");
        assert!(r.valid > 0, "order {n}: {r:?}");
        assert_eq!(r.underestimates, 0, "order {n}: error above the estimate");
        assert_eq!(r.inconsistent, 0, "order {n}: estimate and status disagree");
        assert!(
            r.ratios.len() > r.cases / 2 && !r.ratios_near.is_empty(),
            "order {n}: the estimate is checked on most cases, near singularities too"
        );
    }
}

/// Arms whose upper arm (c2) or forearm (kappa) is short against the other, by a factor
/// 10^-u, u uniform in [0, 9], at random joints (away from singularities): joint 2's angle
/// then comes from the direction of the short side, and its errors grow like
/// `eps (c2 + kappa)^2 / (c2 kappa)` at every order, which the arm measure's balance
/// factor must cover. Per order: (cases, valid, false accepts, underestimates, largest
/// `error m^(n+1) / eps`).
fn lopsided<const K: usize>(cases: usize, seed: u64) -> (usize, usize, usize, usize, f64) {
    let n = K - 1;
    let mut rng = Rng::new(seed);
    let (mut total, mut valid, mut false_accept, mut under) = (0, 0, 0, 0);
    let mut gain = 0.0f64;
    for base in published() {
        let mut done = 0;
        while done < cases {
            let mut r = base;
            let f = 10f64.powf(-rng.uniform(0.0, 9.0));
            if rng.unit() < 0.5 {
                r.p.c2 *= f;
            } else {
                r.p.a2 *= f;
                r.p.c3 *= f;
            }
            // Lengths below OPW_LENGTH_TOL of their sum are refused (tests/opw.rs).
            let Ok(arm) = hmd_runtime::OpwArm::new(r.p, r.offsets, r.signs) else {
                continue;
            };
            done += 1;
            let q = random_model::<K>(&mut rng, 0.5);
            let truth = joint_jets(&r, &q);
            let target = HyperState::from_tensor(arm.forward_tensor(&truth)).unwrap();
            let slot = expected_slot(&r, &q.map(|c| c[0]));
            let b = arm.inverse(&target).branches[slot];
            let c = arm.conditioning(&target)[slot];
            let err = joint_error(&b.joints, &truth);
            let m = c.arm.min(c.arm * c.wrist);
            total += 1;
            if err.is_finite() && m > 0.0 {
                gain = gain.max(err * m.powi(n as i32 + 1) / f64::EPSILON);
            }
            if b.status.contains(Status::REACHABLE)
                && b.status.contains(Status::FINITE)
                && (err.is_nan() || err > b.error_estimate)
            {
                under += 1;
            }
            if b.status.is_valid() {
                valid += 1;
                if err > OPW_ACCURACY {
                    false_accept += 1;
                    eprintln!(
                        "false accept: {} order {n}, lengths {:?}: err {err:e}",
                        r.name, r.p
                    );
                }
            }
        }
    }
    (total, valid, false_accept, under, gain)
}

#[test]
fn lopsided_arms_no_false_accepts() {
    let cases = sweep_cases();
    let rows = [
        (0, lopsided::<1>(cases, 11)),
        (1, lopsided::<2>(cases, 12)),
        (3, lopsided::<4>(cases, 14)),
        (6, lopsided::<7>(cases, 17)),
        (8, lopsided::<9>(cases, 19)),
    ];
    println!("order | cases | valid | false accepts | underestimates | max err m^(n+1)/eps");
    for (n, (cases, valid, fa, under, gain)) in rows {
        println!("{n} | {cases} | {valid} | {fa} | {under} | {gain:.3e}");
        assert_eq!(
            fa, 0,
            "order {n}: valid branches off by more than OPW_ACCURACY"
        );
        assert_eq!(under, 0, "order {n}: error above the estimate");
        assert!(valid > 0, "order {n}: no valid branch at all");
    }
}
