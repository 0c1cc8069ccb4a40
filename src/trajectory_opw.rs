//! `hmd trajectory` on an OPW arm: order-3 IK along the path with hmd-runtime's
//! `OpwArm`, one branch slot followed, joint limits checked at every sample.
//!
//! Branch following is by slot: the slots of `OpwArm` are configurations (shoulder
//! front/back, elbow up/down, wrist flip), and a configuration does not change along a
//! smooth path unless the path passes a shoulder, elbow or wrist singularity, where the
//! status bits of that slot drop and the samples are reported not valid. Angles are
//! unwrapped to the multiple of 2 pi nearest the previous sample (the first sample: nearest
//! the start joints when the path starts from joints), so the curves do not jump.

use crate::kin_opw::{check_limits, slot_name};
use crate::output::{
    accepted, angle_distance, derivative_name, tensor_scale, unit, write_atomic, CliResult,
    EXIT_LIMITS_EXCEEDED, EXIT_NO_VALID_BRANCH, EXIT_OK,
};
use crate::plot::{plot, Kind, Panel, Series, BLACK_INDEX};
use crate::trajectory::{
    create_out_dir, error_panel, number, print_summary, sample_time, summary_head, write_csv,
};
use hmd::files::path::{PathSpec, StartPose};
use hmd::files::{short_number, OpwRobot};
use hmd_runtime::{Hmd, OpwArm, OpwConditioning, OpwSolution, Status};
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::Path;

/// Order 3: position, velocity, acceleration, jerk.
const K: usize = 4;

/// The quantities checked against the robot file's `[limits]`, by derivative order.
const QUANTITIES: [&str; 4] = ["position", "velocity", "acceleration", "jerk"];

/// A limit line is drawn when it is within this factor of the largest |value| plotted.
const LIMIT_SPAN: f64 = 3.0;

/// The plot files (one per derivative order) written beside `trajectory.csv`.
const PLOTS: [&str; 4] = ["position", "velocity", "acceleration", "jerk"];

/// One sample of the followed branch.
struct Sample {
    t: f64,
    status: Status,
    /// Every status bit set and the forward-kinematics residual gate passed.
    valid: bool,
    fk_residual: f64,
    /// `OpwBranch::error_estimate` of the followed slot.
    error_estimate: f64,
    conditioning: OpwConditioning,
    /// Angles unwrapped along the path.
    joints: [Hmd<f64, K>; 6],
    /// `exceeded[k][j]`: joint `j`'s derivative `k` (0 the position) is beyond its limit
    /// (checked on valid samples only).
    exceeded: [[bool; 6]; 4],
}

/// The slot followed and why.
fn choose_slot(
    first: &OpwSolution<K>,
    valid: &[bool; 8],
    start: &StartPose,
    requested: Option<usize>,
) -> (usize, String) {
    if let Some(s) = requested {
        return (s, "given with --branch".to_string());
    }
    if let StartPose::Angles(q) = start {
        let distance = |slot: usize| {
            first.branches[slot]
                .joints
                .iter()
                .zip(q)
                .map(|(j, a)| angle_distance(j.re.c[0], *a))
                .fold(
                    0.0f64,
                    |m, d| if d.is_nan() { f64::INFINITY } else { m.max(d) },
                )
        };
        let best = (0..8)
            .min_by(|a, b| distance(*a).total_cmp(&distance(*b)))
            .unwrap_or(0);
        return (
            best,
            format!(
                "the branch through the path's start joints (largest angle difference {:.1e} rad)",
                distance(best)
            ),
        );
    }
    match (0..8).find(|s| valid[*s]) {
        Some(s) => (s, "the first slot valid at t = 0".to_string()),
        None => (0, "no slot is valid at t = 0; slot 0 followed".to_string()),
    }
}

/// Shifts each angle by the multiple of 2 pi that brings it nearest `reference`.
fn unwrap_to(joints: &mut [Hmd<f64, K>; 6], reference: &[f64; 6]) {
    for (q, r) in joints.iter_mut().zip(reference) {
        let shift = ((r - q.re.c[0]) / TAU).round();
        if shift.is_finite() {
            q.re.c[0] += TAU * shift;
        }
    }
}

/// Runs `hmd trajectory` for an OPW arm; `out` is (directory, CSV to stdout).
#[allow(clippy::too_many_arguments)]
pub fn write_all(
    robot: &OpwRobot,
    arm: &OpwArm<f64>,
    spec: &PathSpec,
    path_path: &Path,
    samples: usize,
    out: (&Path, bool),
    inputs: &[&Path],
    requested: Option<usize>,
) -> CliResult {
    let (out, to_stdout) = out;
    let shown_path = crate::escape(&path_path.display().to_string());
    let mut rows: Vec<Sample> = Vec::with_capacity(samples);
    let mut slot = 0;
    let mut why = String::new();
    let mut states = Vec::with_capacity(samples);
    for i in 0..samples {
        let t = sample_time(i, samples, spec.duration);
        let state = spec.hyper_state::<K>(arm, t).map_err(|e| {
            format!(
                "{shown_path}: the path's pose at t = {}: {e}",
                short_number(t)
            )
        })?;
        states.push((t, state));
    }
    // The whole path in one batch (on all cores; the same results as one call per sample).
    let targets: Vec<_> = states.iter().map(|(_, s)| *s).collect();
    let mut solutions = vec![hmd_runtime::OpwSolution::placeholder(); samples];
    arm.inverse_tracked_many_par(0, &targets, &mut solutions)?;
    for (i, ((t, state), sol)) in states.iter().zip(&solutions).enumerate() {
        let t = *t;
        let scale = tensor_scale(state.tensor());
        let valid: [bool; 8] = core::array::from_fn(|s| {
            accepted(
                sol.branches[s].status.is_valid(),
                sol.branches[s].fk_residual,
                scale,
            )
        });
        if i == 0 {
            (slot, why) = choose_slot(sol, &valid, &spec.start, requested);
        }
        let b = &sol.branches[slot];
        let mut joints = b.joints;
        let reference = match (rows.last(), &spec.start) {
            (Some(p), _) => Some(p.joints.map(|j| j.re.c[0])),
            (None, StartPose::Angles(q)) => Some(*q),
            (None, _) => None,
        };
        if let Some(r) = reference {
            unwrap_to(&mut joints, &r);
        }
        let mut exceeded = [[false; 6]; 4];
        if valid[slot] {
            for v in check_limits(&joints, &robot.limits).violations {
                if let Some(k) = QUANTITIES.iter().position(|q| *q == v.quantity) {
                    exceeded[k][v.joint - 1] = true;
                }
            }
        }
        rows.push(Sample {
            t,
            status: b.status,
            valid: valid[slot],
            fk_residual: b.fk_residual,
            error_estimate: b.error_estimate,
            conditioning: arm.conditioning(state)[slot],
            joints,
            exceeded,
        });
    }
    create_out_dir(out, to_stdout)?;

    // CSV.
    let suffixes = ["", "_dot", "_ddot", "_dddot"];
    let mut csv = String::from(
        "t,slot,status,valid,fk_residual,error_estimate,arm_conditioning,wrist_conditioning",
    );
    for j in 1..=6 {
        for s in suffixes {
            write!(csv, ",theta{j}{s}").ok();
        }
    }
    for j in 1..=6 {
        for q in QUANTITIES {
            write!(csv, ",theta{j}_{q}_exceeded").ok();
        }
    }
    csv.push('\n');
    // Checked: derivative k of joint j has a finite bound in the robot file (an empty
    // field where it has none, or the sample is not valid: not checked, not "within").
    // `checked[j][k]`, joint-major as the columns.
    let by_quantity: [[bool; 6]; 4] = core::array::from_fn(|k| robot.limits.finite(k));
    let checked: [[bool; 4]; 6] = core::array::from_fn(|j| by_quantity.map(|f| f[j]));
    for r in &rows {
        write!(
            csv,
            "{},{slot},{},{},{},{},{},{}",
            number(r.t),
            r.status.0,
            u8::from(r.valid),
            number(r.fk_residual),
            number(r.error_estimate),
            number(r.conditioning.arm),
            number(r.conditioning.wrist)
        )
        .ok();
        for q in &r.joints {
            for v in q.re.derivatives() {
                csv.push(',');
                csv.push_str(&number(v));
            }
        }
        for (j, joint) in checked.iter().enumerate() {
            for (k, &checked) in joint.iter().enumerate() {
                if r.valid && checked {
                    write!(csv, ",{}", u8::from(r.exceeded[k][j])).ok();
                } else {
                    csv.push(',');
                }
            }
        }
        csv.push('\n');
    }
    write_csv(&csv, (out, to_stdout), inputs)?;

    // Plots.
    let name = crate::escape(&robot.name);
    let configuration = slot_name(slot);
    let mut written = vec![];
    for (k, file_name) in PLOTS.iter().enumerate() {
        let (panel, note) = derivative_panel(&rows, k, robot.limits.bounds(k), spec.duration);
        let file = out.join(format!("{file_name}.svg"));
        let title = format!(
            "{name}: joint {file_name} along {shown_path}, slot {slot} ({configuration}){note}"
        );
        if !to_stdout {
            let svg = plot(&file, &title, &[panel])?;
            write_atomic(&file, svg.as_bytes(), inputs)?;
            written.push(format!("{file_name}.svg"));
        }
    }
    let ratio_panels: Vec<Panel> = (1..4)
        .filter_map(|k| {
            // A quantity with no finite limit has no ratio to plot.
            let bound = robot.limits.derivative(k)?;
            let finite = robot.limits.finite(k);
            finite
                .contains(&true)
                .then(|| ratio_panel(&rows, k, bound, &finite, spec.duration))
        })
        .collect();
    if !to_stdout {
        let file = out.join("error.svg");
        let title = format!(
            "{name}: estimated error of slot {slot} ({configuration}) along {shown_path} (log10)"
        );
        let points = rows.iter().map(|r| (r.t, r.error_estimate)).collect();
        let panel = error_panel(
            vec![(format!("slot {slot}"), points)],
            hmd_runtime::OPW_ACCURACY,
            spec.duration,
        );
        let svg = plot(&file, &title, &[panel])?;
        write_atomic(&file, svg.as_bytes(), inputs)?;
        written.push("error.svg".to_string());
    }
    if !to_stdout && !ratio_panels.is_empty() {
        let file = out.join("limits.svg");
        let title = format!("{name}: |joint derivative| / limit along {shown_path}");
        let svg = plot(&file, &title, &ratio_panels)?;
        write_atomic(&file, svg.as_bytes(), inputs)?;
        written.push("limits.svg".to_string());
    }

    // Summary.
    let written: Vec<&str> = written.iter().map(String::as_str).collect();
    let mut s = summary_head(
        (samples, spec.duration),
        (out, to_stdout),
        &written,
        rows.iter().filter(|r| r.valid).map(|r| r.fk_residual),
        ("sample", "no sample of the followed branch is valid"),
    );
    writeln!(s, "followed branch: slot {slot} ({configuration}), {why}").ok();
    let invalid: Vec<f64> = rows.iter().filter(|r| !r.valid).map(|r| r.t).collect();
    writeln!(
        s,
        "samples where the followed branch is not valid: {} of {samples}",
        invalid.len()
    )
    .ok();
    let mut any_exceeded = false;
    let any_valid = rows.iter().any(|r| r.valid);
    if robot.limits.is_empty() {
        // Never a vacuous "within": there is nothing to be within.
        writeln!(
            s,
            "joint limits: none given (the robot file has no [limits], or an empty one): not checked"
        )
        .ok();
    }
    for (k, q) in QUANTITIES.iter().enumerate() {
        if robot.limits.is_empty() {
            break;
        }
        if robot.limits.bounds(k).is_none() {
            writeln!(s, "{q} limits: none given").ok();
            continue;
        }
        if !robot.limits.finite(k).contains(&true) {
            writeln!(
                s,
                "{q} limits: none finite (inf for every joint): not checked"
            )
            .ok();
            continue;
        }
        if !any_valid {
            writeln!(s, "{q} limits: not checked (no valid sample)").ok();
            continue;
        }
        let count = rows
            .iter()
            .filter(|r| r.exceeded[k].contains(&true))
            .count();
        if count == 0 {
            writeln!(s, "{q} limits: within at every valid sample").ok();
            continue;
        }
        any_exceeded = true;
        let per_joint: Vec<String> = (0..6)
            .filter_map(|j| {
                let n = rows.iter().filter(|r| r.exceeded[k][j]).count();
                let first = rows.iter().find(|r| r.exceeded[k][j])?.t;
                Some(format!(
                    "joint {} at {n} (first t = {})",
                    j + 1,
                    short_number(first)
                ))
            })
            .collect();
        writeln!(
            s,
            "{q} limits: EXCEEDED at {count} of {samples} samples: {}",
            per_joint.join(", ")
        )
        .ok();
    }
    print_summary(&s, to_stdout)?;
    if !invalid.is_empty() {
        eprintln!(
            "hmd: {} sample(s) where the followed branch (slot {slot}) is not valid, first at t = {} \
             (see the status column; exit status {EXIT_NO_VALID_BRANCH})",
            invalid.len(),
            short_number(invalid[0])
        );
        return Ok(EXIT_NO_VALID_BRANCH);
    }
    if any_exceeded {
        eprintln!(
            "hmd: joint limits of the robot file are exceeded (see the *_exceeded columns; exit \
             status {EXIT_LIMITS_EXCEEDED})"
        );
        return Ok(EXIT_LIMITS_EXCEEDED);
    }
    Ok(EXIT_OK)
}

/// A line over the whole duration at `y`.
fn level(name: String, color: usize, y: f64, duration: f64) -> Series {
    Series {
        name,
        color,
        light: false,
        kind: Kind::Dashed,
        points: vec![(0.0, y), (duration, y)],
    }
}

/// Joint `j`'s curve `f` over the valid samples (invalid ones leave gaps), and marks on
/// it where its derivative `k` is beyond the limit (none without a limit).
fn curve_and_marks(
    rows: &[Sample],
    (k, j): (usize, usize),
    name: String,
    f: &dyn Fn(&Hmd<f64, K>) -> f64,
) -> [Series; 2] {
    let value = |r: &Sample| if r.valid { f(&r.joints[j]) } else { f64::NAN };
    let theta = derivative_name(&format!("theta{}", j + 1), k);
    [
        Series::line(
            name,
            j,
            false,
            rows.iter().map(|r| (r.t, value(r))).collect(),
        ),
        Series {
            name: format!("{theta} beyond its limit"),
            color: j,
            light: false,
            kind: Kind::Marks,
            points: rows
                .iter()
                .filter(|r| r.exceeded[k][j])
                .map(|r| (r.t, value(r)))
                .collect(),
        },
    ]
}

/// Derivative `k` of the six joints, the limits as dashed lines and the samples beyond
/// them as marks; and a note for the title when limits far beyond the curves are left
/// out.
fn derivative_panel(
    rows: &[Sample],
    k: usize,
    bounds: Option<[[f64; 2]; 6]>,
    duration: f64,
) -> (Panel, String) {
    // The largest |value| over the joints and valid samples: limits beyond
    // LIMIT_SPAN times it are not drawn (they would flatten the curves; limits.svg
    // shows every ratio).
    let scale = rows
        .iter()
        .filter(|r| r.valid)
        .flat_map(|r| r.joints.iter().map(|q| q.re.derivatives()[k].abs()))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let mut series = Vec::new();
    let mut hidden = false;
    for j in 0..6 {
        let theta = derivative_name(&format!("theta{}", j + 1), k);
        series.extend(curve_and_marks(rows, (k, j), theta.clone(), &|q| {
            q.re.derivatives()[k]
        }));
        if let Some(b) = bounds {
            // One legend entry for both lines.
            let mut name = format!("{theta} limits");
            for y in b[j] {
                if !y.is_finite() {
                    continue;
                }
                if y.abs() > LIMIT_SPAN * scale.max(1e-3) {
                    hidden = true;
                    continue;
                }
                series.push(level(std::mem::take(&mut name), j, y, duration));
            }
        }
    }
    let note = if hidden {
        format!(" (limits beyond {LIMIT_SPAN}x the curves not drawn: see limits.svg)")
    } else {
        String::new()
    };
    let panel = Panel {
        y_label: format!("{} [{}]", derivative_name("theta", k), unit("rad", k)),
        series,
        legend_lower_left: false,
    };
    (panel, note)
}

/// `|theta^(k)| / limit` of each joint, the limit (1) as a dashed line, marks beyond it.
fn ratio_panel(
    rows: &[Sample],
    k: usize,
    bound: &[f64; 6],
    finite: &[bool; 6],
    duration: f64,
) -> Panel {
    let mut series = Vec::new();
    for (j, limit) in bound.iter().enumerate() {
        // An infinite limit (none for this joint): a ratio of 0 everywhere, not drawn.
        if !finite[j] {
            continue;
        }
        let theta = derivative_name(&format!("theta{}", j + 1), k);
        series.extend(curve_and_marks(
            rows,
            (k, j),
            format!("|{theta}| / limit"),
            &|q| q.re.derivatives()[k].abs() / limit,
        ));
    }
    series.push(level(
        format!("{} limit", QUANTITIES[k]),
        BLACK_INDEX,
        1.0,
        duration,
    ));
    Panel {
        y_label: format!(
            "|{}| / {} limit",
            derivative_name("theta", k),
            QUANTITIES[k]
        ),
        series,
        legend_lower_left: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmd_runtime::{OpwBranch, OpwSolution};

    fn solution(angles: [[f64; 6]; 8], valid: [bool; 8]) -> OpwSolution<K> {
        OpwSolution {
            branches: core::array::from_fn(|s| OpwBranch {
                joints: angles[s].map(|a| Hmd::from_coefficients([a, 0.0, 0.0, 0.0], [0.0; K])),
                status: if valid[s] { Status::VALID } else { Status(0) },
                error_estimate: if valid[s] { 0.0 } else { f64::INFINITY },
                fk_residual: 0.0,
            }),
        }
    }

    #[test]
    fn the_slot_through_the_start_joints_is_followed() {
        let mut angles = [[0.0; 6]; 8];
        for (s, a) in angles.iter_mut().enumerate() {
            *a = [s as f64 * 0.3; 6];
        }
        // Slot 5's angles, given 2 pi away on joint 1: still slot 5.
        let mut start = angles[5];
        start[0] += TAU;
        let sol = solution(angles, [true; 8]);
        let (slot, why) = choose_slot(&sol, &[true; 8], &StartPose::Angles(start), None);
        assert_eq!(slot, 5, "{why}");
        assert!(why.contains("start joints"));
        // --branch wins; a pose start takes the first valid slot.
        assert_eq!(
            choose_slot(&sol, &[true; 8], &StartPose::Angles(start), Some(2)).0,
            2
        );
        let pose = StartPose::Pose {
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            position: [0.0; 3],
        };
        let mut valid = [false; 8];
        valid[3] = true;
        valid[6] = true;
        assert_eq!(choose_slot(&sol, &valid, &pose, None).0, 3);
        let (slot, why) = choose_slot(&sol, &[false; 8], &pose, None);
        assert_eq!(slot, 0);
        assert!(why.contains("no slot is valid"), "{why}");
        // NaN angles are never nearest.
        angles[0] = [f64::NAN; 6];
        let sol = solution(angles, [true; 8]);
        let (slot, _) = choose_slot(&sol, &[true; 8], &StartPose::Angles([0.0; 6]), None);
        assert_eq!(slot, 1);
    }

    #[test]
    fn unwrapping_shifts_by_whole_turns_only() {
        let mut j = [0.1, -3.1, 3.1, 0.0, f64::NAN, 1.0]
            .map(|a| Hmd::from_coefficients([a, 0.5, 0.0, 0.0], [0.0; K]));
        unwrap_to(&mut j, &[0.1 + TAU, 3.1, -3.1, -0.2, 0.0, 1.0]);
        let got = j.map(|q| q.re.c[0]);
        assert!((got[0] - (0.1 + TAU)).abs() < 1e-12);
        assert!((got[1] - (-3.1 + TAU)).abs() < 1e-12);
        assert!((got[2] - (3.1 - TAU)).abs() < 1e-12);
        assert_eq!(got[3], 0.0);
        assert!(got[4].is_nan());
        assert_eq!(got[5], 1.0);
        assert!(j.iter().all(|q| q.re.c[1] == 0.5), "rates untouched");
    }
}
