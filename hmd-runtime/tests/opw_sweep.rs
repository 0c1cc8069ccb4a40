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
use core::f64::consts::PI;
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
    let mut rng = Rng::new(seed);
    let mut row = Row::default();
    for r in published() {
        let arm = arm(&r);
        let p = r.p;
        let (psi3, k) = (p.a2.atan2(p.c3), p.a2.hypot(p.c3));
        let reach = p.a1.abs() + p.c2 + k;
        let mut done = 0;
        while done < cases {
            let mut q = random_model::<K>(&mut rng, 0.5);
            let d = 10f64.powf(-rng.uniform(0.0, 7.0)) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
            match done % 3 {
                0 => q[4][0] = d,
                1 => q[2][0] = d - psi3,
                _ => {
                    let s = (d.abs() * reach - p.a1 - p.c2 * q[1][0].sin()) / k;
                    if s.abs() > 1.0 {
                        continue;
                    }
                    q[2][0] = if rng.unit() < 0.5 {
                        s.asin()
                    } else {
                        PI - s.asin()
                    } - q[1][0]
                        - psi3;
                }
            }
            done += 1;
            let truth = joint_jets(&r, &q);
            let target = HyperState::from_tensor(arm.forward_tensor(&truth)).unwrap();
            let slot = expected_slot(&r, &q.map(|c| c[0]));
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
                    row.worst = format!("{} kind {} m {m:e} (arm {:e} wrist {:e}) err {err:e} {} q0 {:?} slot {slot}", r.name, (done - 1) % 3, c.arm, c.wrist, b.status, q.map(|c| c[0]));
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
        }
    }
    row
}

#[test]
fn no_false_accepts_near_singularities() {
    let cases: usize = std::env::var("HMD_OPW_SWEEP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60);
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
