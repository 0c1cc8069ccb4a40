//! The OPW running error bound (`OpwArm::inverse_tracked`) against a double-double
//! reference on the same target: the targets of `opw_sweep` (random joint jets pushed
//! towards the wrist, elbow and shoulder singularities, distance 10^-u, u uniform in
//! [0, 7]) on the four published arms, every slot. A slot is judged where the reference
//! is itself accurate to far below 1e-9: its error is that of the f64 computation scaled
//! by the ratio of the unit roundoffs (2^-104 / 2^-52), estimated by the order-aware
//! conditioning estimate or by the running bound (the same operations on the same inputs),
//! whichever is smaller, as `status_sweep` does for the 3C chain. Asserted:
//! - the joints bit-equal to `inverse`'s (a NaN's sign aside);
//! - valid exactly where REACHABLE, FINITE and the bound at most `OPW_ACCURACY`;
//! - no judged slot valid by the running bound with an error above `OPW_ACCURACY`, and
//!   every valid slot judged;
//! - the bound at least the error wherever it is at most 1e-6 (the first-order analysis
//!   holds there);
//! - the running bound accepting at least what the conditioning rule accepts, in total.
//!
//! CI runs a bounded sample; README's table:
//! `HMD_OPW_TRACKED=1000 cargo test -p hmd-runtime --release --test opw_tracked -- --nocapture`.

mod common;
mod dd;
mod opw_common;

use common::angle_diff;
use dd::{dd_tensor, Dd};
use hmd_runtime::{Hmd, HyperState, OpwArm, Status, OPW_ACCURACY};
use opw_common::*;

fn to_dd_arm(arm: &OpwArm<f64>) -> OpwArm<Dd> {
    OpwArm::new_unchecked(
        arm.parameters().map(Dd::new),
        arm.offsets().map(Dd::new),
        arm.sign_corrections().map(Dd::new),
    )
}

/// Largest `|x - x_ref| / max(1, |x_ref|)` over a slot's coefficients (angles modulo
/// 2 pi); infinite where either is not finite.
fn error_against<const K: usize>(got: &[Hmd<f64, K>; 6], reference: &[Hmd<Dd, K>; 6]) -> f64 {
    let mut worst = 0.0f64;
    for (g, r) in got.iter().zip(reference) {
        for k in 0..K {
            let (x, w) = (g.re.c[k], r.re.c[k]);
            let e = if k == 0 {
                angle_diff(x, w.to_f64())
            } else {
                (Dd::new(x) - w).to_f64() / w.to_f64().abs().max(1.0)
            };
            if !e.is_finite() {
                return f64::INFINITY;
            }
            worst = worst.max(e.abs());
        }
    }
    worst
}

#[derive(Default, Debug)]
struct Row {
    slots: usize,
    unjudged: usize,
    bad: usize,
    tracked_valid: usize,
    rule_valid: usize,
    false_accepts: usize,
    /// Valid by the running bound but not judged (must be none).
    valid_unjudged: usize,
    /// Judged slots with a bound at most 1e-6 below the error (must be none).
    small_under: usize,
    worst_accepted: f64,
    /// Judged, accurate slots that the rule rejects and the running bound accepts.
    rescued: usize,
}

fn sweep<const K: usize>(cases: usize, seed: u64) -> Row {
    let mut row = Row::default();
    near_singular_cases::<K>(cases, seed, |arm, r, _, q| {
        let arm_dd = to_dd_arm(arm);
        let truth = joint_jets(r, &q);
        let target = HyperState::from_tensor(arm.forward_tensor(&truth)).unwrap();
        let rule = arm.inverse(&target);
        let tracked = arm.inverse_tracked(&target);
        let reference = arm_dd.inverse_raw(&dd_tensor(target.tensor()));
        for slot in 0..8 {
            let (b, c) = (tracked.branches[slot], rule.branches[slot]);
            for (x, y) in b.joints.iter().zip(&c.joints) {
                for (u, v) in x.re.c.iter().zip(&y.re.c) {
                    assert!(
                        u.to_bits() == v.to_bits() || (u.is_nan() && v.is_nan()),
                        "{} slot {slot}: joints differ: {x:?} {y:?}",
                        r.name
                    );
                }
            }
            // Valid exactly where REACHABLE, FINITE and the bound at most the tolerance;
            // the bound infinite where the slot is not REACHABLE or FINITE.
            let solvable =
                b.status.contains(Status::REACHABLE) && b.status.contains(Status::FINITE);
            assert_eq!(
                b.status.is_valid(),
                solvable && b.error_estimate <= OPW_ACCURACY,
                "{} slot {slot}: {b:?}",
                r.name
            );
            assert!(solvable || b.error_estimate == f64::INFINITY, "{b:?}");
            row.slots += 1;
            row.tracked_valid += b.status.is_valid() as usize;
            row.rule_valid += c.status.is_valid() as usize;
            let ref_estimate =
                (c.error_estimate * f64::EPSILON).min(b.error_estimate * f64::EPSILON);
            if ref_estimate.is_nan() || ref_estimate >= 1e-3 * OPW_ACCURACY {
                row.unjudged += 1;
                if b.status.is_valid() {
                    row.valid_unjudged += 1;
                }
                continue;
            }
            let error = error_against(&b.joints, &reference.joints[slot]);
            let bad = error.is_nan() || error > OPW_ACCURACY;
            row.bad += bad as usize;
            if b.status.is_valid() {
                row.worst_accepted = row.worst_accepted.max(error);
                if bad {
                    row.false_accepts += 1;
                    eprintln!(
                        "false accept: {} order {} slot {slot}: error {error:e}, bound {:e}",
                        r.name,
                        K - 1,
                        b.error_estimate
                    );
                }
                if !c.status.is_valid() && !bad {
                    row.rescued += 1;
                }
            }
            if b.error_estimate <= 1e-6 && error > b.error_estimate {
                row.small_under += 1;
                eprintln!(
                    "bound under the error: {} order {} slot {slot}: error {error:e}, \
                         bound {:e}",
                    r.name,
                    K - 1,
                    b.error_estimate
                );
            }
        }
    });
    row
}

#[test]
fn running_bound_is_sound_and_rejects_fewer() {
    // Cases per arm and order: `HMD_OPW_TRACKED`, 24 in CI.
    let n = cases_from_env("HMD_OPW_TRACKED", 24);
    let rows = [
        (0, sweep::<1>(n, 11)),
        (1, sweep::<2>(n, 12)),
        (2, sweep::<3>(n, 13)),
        (3, sweep::<4>(n, 14)),
        (4, sweep::<5>(n, 15)),
        (6, sweep::<7>(n, 17)),
        (8, sweep::<9>(n, 19)),
    ];
    println!(
        "order | slots | unjudged | bad | valid (rule) | valid (running bound) | of which \
         rejected by the rule | false accepts | worst accepted error"
    );
    for (order, r) in &rows {
        println!(
            "{order} | {} | {} | {} | {} | {} | {} | {} | {:.2e}",
            r.slots,
            r.unjudged,
            r.bad,
            r.rule_valid,
            r.tracked_valid,
            r.rescued,
            r.false_accepts,
            r.worst_accepted
        );
    }
    for (order, r) in &rows {
        assert_eq!(r.false_accepts, 0, "order {order}: {r:?}");
        assert_eq!(r.valid_unjudged, 0, "order {order}: {r:?}");
        assert_eq!(r.small_under, 0, "order {order}: {r:?}");
        assert!(r.worst_accepted <= OPW_ACCURACY, "order {order}: {r:?}");
    }
    let (rule, tracked): (usize, usize) = rows.iter().fold((0, 0), |(a, b), (_, r)| {
        (a + r.rule_valid, b + r.tracked_valid)
    });
    assert!(
        tracked >= rule,
        "running bound {tracked} valid, rule {rule}"
    );
    assert!(
        rows.iter().any(|(_, r)| r.rescued > 0),
        "the running bound accepts some accurate slots the rule rejects: {rows:?}"
    );
}
