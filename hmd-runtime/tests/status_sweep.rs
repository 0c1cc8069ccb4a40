//! Status sweep: a branch reported valid is accurate. Orders 0-10, random reachable
//! targets, deliberately near-singular (`d -> 0`) and near-degenerate (`R u3 -> +-u1`)
//! ones, and random ones on chains with nearly parallel consecutive axes or far from the
//! origin; the reference is the same generic `inverse_raw` run in double-double arithmetic
//! on the (double-rounded) target, i.e. the exact solution for the given target to ~1e-30.
//! Both status rules are judged: the conditioning estimate of `inverse_raw` (the emitted
//! `ik` kernels, `Chain3C::inverse`) and the running error bound of `inverse_tracked_raw`
//! (`Chain3C::inverse_tracked`, the emitted `ik_error` kernels).
//!
//! `HMD_SWEEP_CASES=N` sets the cases per order and kind (CI default below); the script
//! `scripts/status_sweep` runs the ignored full sweep in release and prints the table.

mod common;
mod dd;

use common::{cross, degenerate_alpha2, dot, norm, rotate, Rng};
use dd::{dd_tensor, Dd};
use hmd_runtime::{Chain3C, DualTensor, Hmd, Line, Status, VALID_TOL};

/// The kinds of target, each swept at every order.
const KINDS: [Kind; 5] = [
    Kind::Random,
    Kind::NearSingular,
    Kind::NearDegenerate,
    Kind::NearParallel,
    Kind::Far,
];

/// Cases per order and kind in CI (debug build).
const CI_CASES: usize = 200;

/// A standard normal sample (Box-Muller).
fn normal(rng: &mut Rng) -> f64 {
    let u = rng.unit().max(1e-300);
    let v = rng.unit();
    (-2.0 * u.ln()).sqrt() * (core::f64::consts::TAU * v).cos()
}

fn normal_point(rng: &mut Rng) -> [f64; 3] {
    [0, 1, 2].map(|_| normal(rng))
}

/// Which kind of target a case is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    /// Random joints: the typical case.
    Random,
    /// alpha2 within ~m of an extremum of `a cos + b sin`: `d / sqrt(a^2 + b^2) ~ m`.
    NearSingular,
    /// A chain with equal cone angles of u1 and u3 about u2 and alpha2 within ~m of the
    /// angle that maps u3 to +-u1: `|u1 x R u3| ~ m`.
    NearDegenerate,
    /// Random joints on a chain whose u2 is nearly parallel to u1 or to u3: the sine
    /// log-uniform in [1e-5, 0.2] (the other kinds keep consecutive axes 0.2 apart).
    NearParallel,
    /// Random joints on a chain far from the origin: every line's point shifted by one
    /// vector of length log-uniform in [1, 1e5] (large moments and translations).
    Far,
}

/// A joint: angle U(-pi, pi), every other coefficient N(0, 1).
fn joint<const K: usize>(rng: &mut Rng) -> Hmd<f64, K> {
    let mut re = [0.0; K];
    let mut du = [0.0; K];
    re[0] = rng.uniform(-core::f64::consts::PI, core::f64::consts::PI);
    for r in re.iter_mut().skip(1) {
        *r = normal(rng);
    }
    for d in du.iter_mut() {
        *d = normal(rng);
    }
    Hmd::from_coefficients(re, du)
}

fn log_uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    (rng.uniform(lo.ln(), hi.ln())).exp()
}

fn sign(rng: &mut Rng) -> f64 {
    if rng.unit() < 0.5 {
        -1.0
    } else {
        1.0
    }
}

/// A chain and its generating joints for one case.
fn case<const K: usize>(rng: &mut Rng, kind: Kind) -> (Chain3C<f64>, [Hmd<f64, K>; 3]) {
    loop {
        let mut u = [0, 1, 2].map(|_| rng.unit_vector());
        if kind == Kind::NearDegenerate {
            // u3 on the cone of u1 about u2 (or of -u1): R2(beta) u3 = +-u1 is reachable.
            let beta = rng.uniform(-3.0, 3.0);
            let s = sign(rng);
            u[2] = rotate(u[1], beta, u[0]).map(|x| s * x);
        }
        if kind == Kind::NearParallel {
            // u2 at angle asin(s) from u1 or from u3, about a random perpendicular axis.
            let s = log_uniform(rng, 1e-5, 0.2);
            let other = if rng.unit() < 0.5 { 0 } else { 2 };
            let w = cross(u[other], rng.unit_vector());
            let axis = w.map(|x| x / norm(w));
            u[1] = rotate(axis, s.asin(), u[other]);
            let far = 2 - other;
            if norm(cross(u[1], u[far])) < 0.2 {
                continue;
            }
        } else if norm(cross(u[1], u[0])) < 0.2 || norm(cross(u[1], u[2])) < 0.2 {
            continue;
        }
        let shift = if kind == Kind::Far {
            let l = log_uniform(rng, 1.0, 1e5);
            rng.unit_vector().map(|x| x * l)
        } else {
            [0.0; 3]
        };
        let lines = [0, 1, 2].map(|i| {
            let p = normal_point(rng);
            Line::through_point(u[i], [0, 1, 2].map(|j| p[j] + shift[j])).unwrap()
        });
        let chain = Chain3C::new(lines).expect("axes checked non-parallel");
        let mut joints: [Hmd<f64, K>; 3] = core::array::from_fn(|_| joint(rng));
        // HMD_SWEEP_TIME_SCALE=s: coefficient k times s^k (a trajectory s times faster).
        if let Some(ts) = std::env::var("HMD_SWEEP_TIME_SCALE")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
        {
            for j in joints.iter_mut() {
                for k in 1..K {
                    j.re.c[k] *= ts.powi(k as i32);
                    j.du.c[k] *= ts.powi(k as i32);
                }
            }
        }
        let m = log_uniform(rng, 1e-8, 1e-2) * sign(rng);
        match kind {
            Kind::Random | Kind::NearParallel | Kind::Far => {}
            Kind::NearSingular => {
                // c = a cos(alpha2) + b sin(alpha2) is extremal at atan2(b, a) (+ pi).
                let a = dot(cross(u[1], u[0]), cross(u[1], u[2]));
                let b = dot(u[0], cross(u[1], u[2]));
                let half = if rng.unit() < 0.5 {
                    0.0
                } else {
                    core::f64::consts::PI
                };
                joints[1].re.c[0] = b.atan2(a) + half + m;
            }
            Kind::NearDegenerate => {
                // The alpha2 in [-pi, pi) that makes |u1 x R2 u3| smallest, found on real
                // parts by a scan and golden-section refinement, then offset by m.
                let degenerate = degenerate_alpha2(u);
                joints[1].re.c[0] = degenerate + m;
            }
        }
        return (chain, joints);
    }
}

fn to_dd_chain(chain: &Chain3C<f64>) -> Chain3C<Dd> {
    Chain3C::new_unchecked(
        chain
            .lines()
            .map(|l| Line::new_unchecked(l.direction().map(Dd::new), l.moment().map(Dd::new))),
    )
}

/// The outcome of one branch of one case.
#[derive(Clone, Copy, Debug)]
struct Outcome {
    /// All status bits set.
    valid: bool,
    /// The kernel's estimate of the relative error of its least accurate coefficient.
    estimate: f64,
    /// Largest `|x - x_ref| / max(1, |x_ref|)` over all coefficients (angles mod 2 pi).
    error: f64,
    /// Whether the double-double reference is itself accurate to well below 1e-9.
    judged: bool,
    /// All status bits set by the running error bound (`inverse_tracked_raw`).
    tracked_valid: bool,
    /// The running error bound: largest relative bound over the coefficients.
    tracked: f64,
}

/// Solves one case in f64 and in double-double; compares every coefficient.
fn outcomes<const K: usize>(
    chain: &Chain3C<f64>,
    target: &DualTensor<f64, K>,
    dump: Option<(&str, f64, f64)>,
) -> [Outcome; 2] {
    let raw = chain.inverse_raw(target);
    let tracked = chain.inverse_tracked_raw(target);
    let reference = to_dd_chain(chain).inverse_raw(&dd_tensor(target));
    if let Some((kind, m1, g)) = dump {
        // One line per branch for fitting the estimator: order, kind, m1, g, then per
        // joint and coefficient: |angle error|, |angle|, |translation error|, |translation|.
        for b in 0..2 {
            let mut sigma = 1.0f64;
            for h in target.0.iter().flatten() {
                for k in 1..K {
                    let a = h.re.c[k].abs().max(h.du.c[k].abs());
                    sigma = sigma.max(a.powf(1.0 / k as f64));
                }
            }
            let mut line = format!("{} {kind} {m1:e} {g:e} {sigma:e}", K - 1);
            for j in 0..3 {
                let (x, r) = (raw.joints[b][j], reference.joints[b][j]);
                for k in 0..K {
                    let mut e = (Dd::new(x.re.c[k]) - r.re.c[k]).to_f64();
                    if k == 0 {
                        let tau = core::f64::consts::TAU;
                        e = (e + core::f64::consts::PI).rem_euclid(tau) - core::f64::consts::PI;
                    }
                    let f = (Dd::new(x.du.c[k]) - r.du.c[k]).to_f64();
                    line += &format!(
                        " {:.3e} {:.3e} {:.3e} {:.3e}",
                        e.abs(),
                        r.re.c[k].to_f64().abs(),
                        f.abs(),
                        r.du.c[k].to_f64().abs()
                    );
                }
            }
            println!("DUMP {line}");
        }
    }
    let bits = raw.status_bits();
    let tracked_bits = tracked.status_bits();
    core::array::from_fn(|b| {
        let mut error = 0.0f64;
        for j in 0..3 {
            let (x, r) = (raw.joints[b][j], reference.joints[b][j]);
            for k in 0..K {
                for (v, w, angle) in [
                    (x.re.c[k], r.re.c[k], k == 0),
                    (x.du.c[k], r.du.c[k], false),
                ] {
                    let mut e = (Dd::new(v) - w).to_f64();
                    if angle {
                        let tau = core::f64::consts::TAU;
                        e = (e + core::f64::consts::PI).rem_euclid(tau) - core::f64::consts::PI;
                    }
                    let e = e.abs() / w.to_f64().abs().max(1.0);
                    error = if e.is_nan() {
                        f64::INFINITY
                    } else {
                        error.max(e)
                    };
                }
            }
        }
        // The reference loses accuracy like the f64 solution, scaled by the ratio of the
        // unit roundoffs (2^-104 / 2^-52): its own conditioning estimate, rescaled, or the
        // f64 running bound rescaled (the same operations on the same inputs: the same
        // first-order error coefficients), must be tiny.
        let ref_estimate =
            (reference.error[b].to_f64() * f64::EPSILON).min(tracked.error[b] * f64::EPSILON);
        Outcome {
            valid: Status(bits[b]).is_valid(),
            estimate: raw.error[b],
            error,
            judged: ref_estimate < 1e-3 * VALID_TOL
                && Status(reference.status[b].to_f64() as u32).contains(Status::FINITE),
            tracked_valid: Status(tracked_bits[b]).is_valid(),
            tracked: tracked.error[b],
        }
    })
}

/// How one status rule fared on the judged branches of one order and kind.
#[derive(Clone, Copy, Debug, Default)]
struct Rule {
    false_accepts: usize,
    false_rejects: usize,
    valid: usize,
    worst_accepted: f64,
    /// Judged branches whose error exceeds the estimate (the estimate is a bound when 0).
    underestimates: usize,
    /// Largest error / estimate over judged branches.
    worst_ratio: f64,
}

impl Rule {
    fn judge(&mut self, valid: bool, estimate: f64, error: f64, bad: bool) {
        self.valid += valid as usize;
        self.underestimates += (error > estimate) as usize;
        if error.is_finite() {
            self.worst_ratio = self.worst_ratio.max(error / estimate);
        }
        if valid {
            self.worst_accepted = self.worst_accepted.max(error);
        }
        self.false_accepts += (bad && valid) as usize;
        self.false_rejects += (!bad && !valid) as usize;
    }
}

/// Counts of one order and kind.
#[derive(Clone, Copy, Debug, Default)]
struct Row {
    branches: usize,
    bad: usize,
    unjudged: usize,
    /// The conditioning estimate (`inverse_raw`).
    conditioning: Rule,
    /// The running error bound (`inverse_tracked_raw`).
    tracked: Rule,
    /// Judged branches whose running bound is below 1e-6 but under the error: the
    /// first-order analysis must hold there (it may fail where bounds are O(1)).
    tracked_small_under: usize,
}

fn sweep<const K: usize>(rng: &mut Rng, cases: usize, kind: Kind) -> Row {
    let mut row = Row::default();
    {
        for _ in 0..cases {
            let (chain, joints) = case::<K>(rng, kind);
            let target = chain.forward(&joints);
            let dump = std::env::var("HMD_SWEEP_DUMP").is_ok();
            let dump_data = dump.then(|| {
                let c = chain.conditioning(&target);
                (
                    ["R", "S", "D", "P", "F"][kind as usize],
                    c.regular,
                    c.nondegenerate,
                )
            });
            for o in outcomes(&chain, target.tensor(), dump_data) {
                row.branches += 1;
                if !o.judged {
                    // The reference itself is not accurate here: the f64 branch must be
                    // rejected by both rules (its estimate is ~1e16 times the reference's).
                    row.unjudged += 1;
                    assert!(
                        dump || !(o.valid || o.tracked_valid),
                        "valid branch with an unreliable reference: {o:?}"
                    );
                    continue;
                }
                let bad = o.error.is_nan() || o.error > VALID_TOL;
                row.bad += bad as usize;
                row.conditioning.judge(o.valid, o.estimate, o.error, bad);
                row.tracked.judge(o.tracked_valid, o.tracked, o.error, bad);
                row.tracked_small_under += (o.tracked <= 1e-6 && o.error > o.tracked) as usize;
                if bad && (o.valid || o.tracked_valid) {
                    eprintln!("false accept, order {}, {kind:?}: {o:?}", K - 1);
                }
            }
        }
    }
    row
}

fn run(cases: usize) -> Vec<Row> {
    let mut rng = Rng::new(0x5747_5553_5745_4550);
    let mut rows = Vec::new();
    macro_rules! orders {
        ($($k:literal)*) => { $( for kind in KINDS {
            rows.push((K_ORDER($k), kind, sweep::<$k>(&mut rng, cases, kind)));
        } )* };
    }
    orders!(1 2 3 4 5 6 7 8 9 10 11);
    println!(
        "{:>5} {:>15} {:>9} {:>8} {:>7} | {:>6} {:>15} {:>7} {:>10} {:>9} | {:>6} {:>15} {:>7} {:>10} {:>9} {:>7}",
        "order",
        "targets",
        "branches",
        "unjudged",
        "bad",
        "c:f_acc",
        "c:false_reject",
        "c:valid",
        "c:worst",
        "c:err/est",
        "t:f_acc",
        "t:false_reject",
        "t:valid",
        "t:worst",
        "t:err/est",
        "t:under"
    );
    for (n, kind, r) in &rows {
        let good = r.branches - r.unjudged - r.bad;
        let pct = |x: usize| 100.0 * x as f64 / good.max(1) as f64;
        let (c, t) = (&r.conditioning, &r.tracked);
        println!(
            "{n:>5} {:>15} {:>9} {:>8} {:>7} | {:>7} {:>7} ({:>5.1}%) {:>7} {:>10.2e} {:>9.2e} | {:>7} {:>7} ({:>5.1}%) {:>7} {:>10.2e} {:>9.2e} {:>7}",
            format!("{kind:?}"),
            r.branches,
            r.unjudged,
            r.bad,
            c.false_accepts,
            c.false_rejects,
            pct(c.false_rejects),
            c.valid,
            c.worst_accepted,
            c.worst_ratio,
            t.false_accepts,
            t.false_rejects,
            pct(t.false_rejects),
            t.valid,
            t.worst_accepted,
            t.worst_ratio,
            r.tracked_small_under
        );
    }
    rows.into_iter().map(|(_, _, r)| r).collect()
}

/// The order of `K` coefficients.
#[allow(non_snake_case)]
const fn K_ORDER(k: usize) -> usize {
    k - 1
}

fn cases_from_env(default: usize) -> usize {
    std::env::var("HMD_SWEEP_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

#[test]
fn no_false_accept_at_orders_0_to_10() {
    let rows = run(cases_from_env(CI_CASES));
    assert_sound(&rows);
    // The sweep must exercise both outcomes at every order, or it proves nothing.
    for (n, r) in rows.chunks(KINDS.len()).enumerate() {
        assert!(
            r[0].conditioning.valid > 0 && r[0].tracked.valid > 0,
            "order {n}: no valid random branch at all"
        );
        let rejected: usize = r.iter().map(|r| r.bad + r.unjudged).sum();
        assert!(rejected > 0, "order {n}: no inaccurate branch at all");
    }
}

/// No false accept by either rule, and the running bound a bound wherever it is small.
fn assert_sound(rows: &[Row]) {
    let accepts: usize = rows
        .iter()
        .map(|r| r.conditioning.false_accepts + r.tracked.false_accepts)
        .sum();
    assert_eq!(accepts, 0, "branches reported valid but not accurate");
    let under: usize = rows.iter().map(|r| r.tracked_small_under).sum();
    assert_eq!(
        under, 0,
        "running error bounds below 1e-6 under the actual error"
    );
}

/// The running bound is the sharper rule: on random targets it rejects no more accurate
/// branches than the conditioning rule at any order, and over orders 1-10 together at
/// most 65 % as many (the 10^5 sweep: about 50 %, README).
#[test]
fn running_bound_rejects_fewer() {
    let rows = run(cases_from_env(CI_CASES));
    let (mut t_sum, mut c_sum) = (0, 0);
    for (n, r) in rows.chunks(KINDS.len()).enumerate() {
        let (c, t) = (&r[0].conditioning, &r[0].tracked);
        assert!(
            t.false_rejects <= c.false_rejects,
            "order {n}: running bound rejects {} accurate branches, the conditioning rule {}",
            t.false_rejects,
            c.false_rejects
        );
        if n >= 1 {
            t_sum += t.false_rejects;
            c_sum += c.false_rejects;
        }
    }
    assert!(
        100 * t_sum <= 65 * c_sum,
        "orders 1-10: running bound rejects {t_sum} accurate branches, the conditioning rule {c_sum}"
    );
}

/// The full sweep for the table (`scripts/status_sweep`, release, 10^5 cases per order).
#[test]
#[ignore]
fn full_sweep() {
    let rows = run(cases_from_env(33_334));
    assert_sound(&rows);
}

#[test]
fn double_double_functions_are_accurate() {
    use hmd_runtime::Real;
    // Independent constants: pi/4, e, sqrt(2), ln(2), sin(1) to ~1e-32.
    let pi_4 = Dd {
        hi: core::f64::consts::FRAC_PI_4,
        lo: 3.061_616_997_868_383e-17,
    };
    let e = Dd {
        hi: core::f64::consts::E,
        lo: 1.445_646_891_729_250_2e-16,
    };
    let sqrt2 = Dd {
        hi: core::f64::consts::SQRT_2,
        lo: -9.667_293_313_452_913e-17,
    };
    let ln2 = Dd {
        hi: core::f64::consts::LN_2,
        lo: 2.319_046_813_846_299_6e-17,
    };
    let sin1 = Dd {
        hi: 0.841_470_984_807_896_5,
        lo: 1.776_845_092_935_536e-18,
    };
    let close = |a: Dd, b: Dd| ((a - b).to_f64()).abs() <= 1e-30 * b.to_f64().abs().max(1.0);
    let one = Dd::new(1.0);
    assert!(close(Real::atan2(one, one), pi_4));
    assert!(close(
        Dd::new(-1.0).atan2(Dd::new(-1.0)),
        -(pi_4 * Dd::new(3.0))
    ));
    assert!(close(one.exp(), e));
    assert!(close(Dd::new(2.0).sqrt(), sqrt2));
    assert!(close(Dd::new(2.0).ln(), ln2));
    assert!(close(one.sin(), sin1));
    assert!(close((Dd::new(3.0) * pi_4).sin() * sqrt2, one));
    let mut rng = Rng::new(7);
    for _ in 0..200 {
        let x = Dd::new(rng.uniform(-10.0, 10.0)) / Dd::new(3.0);
        let (s, c) = x.sin_cos();
        assert!(close(s * s + c * c, one), "{x:?}");
        assert!(
            close(s.atan2(c).sin(), s) && close(s.atan2(c).cos(), c),
            "{x:?}"
        );
        assert!(close(x.exp().ln(), x), "{x:?}");
        let y = x.abs() + Dd::new(0.1);
        assert!(close(y.sqrt() * y.sqrt(), y), "{x:?}");
        assert!(close((x / y) * y, x), "{x:?}");
    }
}

/// The safe API carries the raw estimate, and the status follows it: a valid branch's
/// estimate is within `VALID_TOL`, and a branch over it loses REGULAR or NONDEGENERATE;
/// for both rules (`inverse`, `inverse_tracked`).
#[test]
fn error_estimate_drives_the_status() {
    let mut rng = Rng::new(0xe57);
    let (mut valid, mut over) = (0, 0);
    for i in 0..300 {
        let kind = [Kind::Random, Kind::NearSingular, Kind::NearDegenerate][i % 3];
        let (chain, joints) = case::<5>(&mut rng, kind);
        let target = chain.forward(&joints);
        let plain = (chain.inverse_raw(target.tensor()), chain.inverse(&target));
        let tracked = (
            chain.inverse_tracked_raw(target.tensor()),
            chain.inverse_tracked(&target),
        );
        for (raw, sol) in [plain, tracked] {
            for (b, branch) in sol.branches.iter().enumerate() {
                assert_eq!(branch.error_estimate.to_bits(), raw.error[b].to_bits());
                assert_eq!(branch.status.0, raw.status_bits()[b]);
                if branch.status.is_valid() {
                    valid += 1;
                    assert!(branch.error_estimate <= VALID_TOL, "{branch:?}");
                }
                if branch.error_estimate.is_nan() || branch.error_estimate > VALID_TOL {
                    over += 1;
                    assert!(
                        !branch.status.contains(Status::REGULAR)
                            || !branch.status.contains(Status::NONDEGENERATE),
                        "{branch:?}"
                    );
                }
            }
        }
    }
    assert!(
        valid > 0 && over > 0,
        "{valid} valid, {over} over the tolerance"
    );
}
