//! `hmd trajectory`: order-3 IK along a path, branch tracking, CSV and SVG plots.

use crate::output::{
    accepted, angle_distance, derivative_name, print, refuse_inputs, tensor_scale, unit,
    write_atomic, CliResult, OutputError, UsageError, EXIT_NO_VALID_BRANCH, EXIT_OK,
};
use crate::plot::{plot, Kind, Panel, Series};
use hmd::files::path::PathSpec;
use hmd::files::{Robot, RobotFile};
use hmd_runtime::{Branch, Hmd, Status};
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::Path;

/// Order 3: pose, velocity, acceleration, jerk.
const K: usize = 4;
/// The largest number of samples accepted.
pub const MAX_SAMPLES: usize = 100_000;

#[derive(Clone, Copy)]
struct Tracked {
    /// Which branch of the IK (0 primary, 1 secondary) this sample's values come from.
    source: usize,
    status: Status,
    /// Reported valid: every status bit and the forward-kinematics residual gate.
    valid: bool,
    fk_residual: f64,
    error_estimate: f64,
    joints: [Hmd<f64, K>; 3],
}

/// Squared distance of a candidate from the first-order prediction of a tracked branch
/// (angles modulo 2 pi); infinite when not finite.
fn cost(prev: &Tracked, cand: &[Hmd<f64, K>; 3], dt: f64) -> f64 {
    let mut c = 0.0;
    for (p, q) in prev.joints.iter().zip(cand) {
        let a = p.re.c[0] + p.re.c[1] * dt;
        let d = p.du.c[0] + p.du.c[1] * dt;
        c += angle_distance(a, q.re.c[0]).powi(2) + (d - q.du.c[0]).powi(2);
    }
    if c.is_finite() {
        c
    } else {
        f64::INFINITY
    }
}

/// The IK branches of a sample, matched to the tracked branches of the previous sample
/// (nearest neighbour of the first-order prediction, angles modulo 2 pi) and with their
/// angles unwrapped to the multiple of 2 pi nearest the previous sample.
fn track(prev: Option<&[Tracked; 2]>, cand: &[Branch<K>; 2], dt: f64, scale: f64) -> [Tracked; 2] {
    let perm = match prev {
        None => [0, 1],
        Some(p) => {
            let same = cost(&p[0], &cand[0].joints, dt) + cost(&p[1], &cand[1].joints, dt);
            let swap = cost(&p[0], &cand[1].joints, dt) + cost(&p[1], &cand[0].joints, dt);
            if swap < same {
                [1, 0]
            } else {
                [0, 1]
            }
        }
    };
    let mut tracked = [0, 1].map(|b| Tracked {
        source: perm[b],
        status: cand[perm[b]].status,
        valid: accepted(
            cand[perm[b]].status.is_valid(),
            cand[perm[b]].fk_residual,
            scale,
        ),
        fk_residual: cand[perm[b]].fk_residual,
        error_estimate: cand[perm[b]].error_estimate,
        joints: cand[perm[b]].joints,
    });
    if let Some(p) = prev {
        for (b, tb) in tracked.iter_mut().enumerate() {
            for (j, q) in tb.joints.iter_mut().enumerate() {
                let shift = ((p[b].joints[j].re.c[0] - q.re.c[0]) / TAU).round();
                if shift.is_finite() {
                    q.re.c[0] += TAU * shift;
                }
            }
        }
    }
    tracked
}

/// A CSV number: shortest round-trip form, in exponent form when very small or large.
pub(crate) fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Creates the output directory (unless the CSV goes to stdout).
pub(crate) fn create_out_dir(out: &Path, to_stdout: bool) -> Result<(), OutputError> {
    if to_stdout {
        return Ok(());
    }
    std::fs::create_dir_all(out).map_err(|e| {
        OutputError(format!(
            "cannot create the directory {}: {e}",
            crate::escape(&out.display().to_string())
        ))
    })
}

/// The summary's first lines: the files written (none with the CSV on stdout), and the
/// largest forward-kinematics residual of the valid samples (`what` names them, `none`
/// says that there are none).
pub(crate) fn summary_head(
    (samples, duration): (usize, f64),
    (out, to_stdout): (&Path, bool),
    plots: &[&str],
    valid_residuals: impl Iterator<Item = f64>,
    (what, none): (&str, &str),
) -> String {
    let mut s = if to_stdout {
        String::new()
    } else {
        format!(
            "{samples} samples over {} s: wrote {}, and {} in {}\n",
            hmd::files::short_number(duration),
            crate::escape(&out.join("trajectory.csv").display().to_string()),
            plots.join(", "),
            crate::escape(&out.display().to_string())
        )
    };
    match valid_residuals.reduce(f64::max) {
        Some(worst) => writeln!(
            s,
            "largest forward-kinematics residual of a valid {what}: {worst:.3e}"
        )
        .ok(),
        None => writeln!(s, "{none}").ok(),
    };
    s
}

/// Writes `DIR/trajectory.csv` atomically, or the CSV to stdout.
pub(crate) fn write_csv(
    csv: &str,
    (out, to_stdout): (&Path, bool),
    inputs: &[&Path],
) -> Result<(), Box<dyn std::error::Error>> {
    if to_stdout {
        print(csv)
    } else {
        write_atomic(&out.join("trajectory.csv"), csv.as_bytes(), inputs)
    }
}

/// Prints the summary: to stdout, or to stderr when the CSV went to stdout.
pub(crate) fn print_summary(s: &str, to_stdout: bool) -> Result<(), Box<dyn std::error::Error>> {
    if to_stdout {
        eprint!("{s}");
        Ok(())
    } else {
        print(s)
    }
}

/// The robot of a trajectory with its kinematics.
enum Kinematics<'a> {
    Chain3C(&'a Robot, hmd_runtime::Chain3C<f64>),
    Opw(&'a hmd::files::OpwRobot, hmd_runtime::OpwArm<f64>),
}

/// Sample `i` of `samples` over `[0, duration]` (the last exactly at `duration`).
pub(crate) fn sample_time(i: usize, samples: usize, duration: f64) -> f64 {
    if i + 1 == samples {
        duration
    } else {
        i as f64 * duration / (samples - 1) as f64
    }
}

/// Runs the command; removes the output directory again on failure when it created it.
/// `branch`: the OPW branch slot to follow (`--branch`; OPW arms only).
pub fn run(
    robot_path: &Path,
    path_path: &Path,
    samples: usize,
    out: &Path,
    branch: Option<usize>,
) -> CliResult {
    if !(2..=MAX_SAMPLES).contains(&samples) {
        return Err(UsageError(format!(
            "--samples must be between 2 and {MAX_SAMPLES}, got {samples}"
        ))
        .into());
    }
    let robot = RobotFile::from_file(robot_path)?;
    let spec = PathSpec::from_file(path_path)?;
    let start_error = |e: String| -> Box<dyn std::error::Error> {
        format!("{}: {e}", crate::escape(&path_path.display().to_string())).into()
    };
    let kinematics = match &robot {
        RobotFile::Chain3C(r) => {
            if branch.is_some() {
                return Err(UsageError(
                    "--branch selects an OPW arm's branch slot; a 3C chain's two branches \
                     are both followed"
                        .to_string(),
                )
                .into());
            }
            let chain = r.chain()?;
            spec.check_start(&chain).map_err(start_error)?;
            Kinematics::Chain3C(r, chain)
        }
        RobotFile::Opw(r) => {
            let arm = r.arm()?;
            spec.check_start(&arm).map_err(start_error)?;
            Kinematics::Opw(r, arm)
        }
    };
    let to_stdout = out == Path::new("-");
    let inputs = [robot_path, path_path];
    if !to_stdout {
        refuse_inputs(out, &inputs)?;
    }
    let created = !to_stdout && !out.exists();
    let result = match kinematics {
        Kinematics::Chain3C(r, chain) => write_all(
            r, &chain, &spec, robot_path, path_path, samples, out, to_stdout, &inputs,
        ),
        Kinematics::Opw(r, arm) => crate::trajectory_opw::write_all(
            r,
            &arm,
            &spec,
            path_path,
            samples,
            (out, to_stdout),
            &inputs,
            branch,
        ),
    };
    if result.is_err() && created {
        // Only what this command wrote: the directory goes only if it is empty then.
        for f in FILES {
            let _ = std::fs::remove_file(out.join(f));
        }
        let _ = std::fs::remove_dir(out);
    }
    result
}

/// The files written into the output directory (3C chains write the first six; OPW arms
/// too, and `limits.svg` when the robot file has derivative limits).
pub(crate) const FILES: [&str; 7] = [
    "trajectory.csv",
    "position.svg",
    "velocity.svg",
    "acceleration.svg",
    "jerk.svg",
    "error.svg",
    "limits.svg",
];

/// The lower end of the error plot: estimates below it (or zero) are drawn at it.
const ERROR_FLOOR: f64 = 1e-20;

/// The error plot: log10 of estimated relative errors over time (`curves`: a legend name
/// and `(t, estimate)` points each, drawn in colours 0, 1, ...), and the validity
/// tolerance `tolerance` as a dashed line. Non-finite estimates (a singular branch) leave
/// a gap; estimates below [`ERROR_FLOOR`] (or zero) are drawn at it.
pub(crate) fn error_panel(
    curves: Vec<(String, Vec<(f64, f64)>)>,
    tolerance: f64,
    duration: f64,
) -> Panel {
    let mut series: Vec<Series> = curves
        .into_iter()
        .enumerate()
        .map(|(b, (name, points))| {
            Series::line(
                format!("log10 estimated error ({name})"),
                b,
                false,
                points
                    .into_iter()
                    .map(|(t, e)| (t, e.max(ERROR_FLOOR).log10()))
                    .collect(),
            )
        })
        .collect();
    series.push(Series {
        name: format!("validity tolerance {tolerance:e} (a branch above it is not valid)"),
        color: crate::plot::BLACK_INDEX,
        light: false,
        kind: Kind::Dashed,
        points: vec![(0.0, tolerance.log10()), (duration, tolerance.log10())],
    });
    Panel {
        y_label: "log10 estimated relative error".to_string(),
        series,
        // Below the tolerance line, where the estimates of a valid branch are.
        legend_lower_left: true,
    }
}

#[allow(clippy::too_many_arguments)]
fn write_all(
    robot: &Robot,
    chain: &hmd_runtime::Chain3C<f64>,
    spec: &PathSpec,
    robot_path: &Path,
    path_path: &Path,
    samples: usize,
    out: &Path,
    to_stdout: bool,
    inputs: &[&Path],
) -> CliResult {
    let _ = robot_path;
    let dt = spec.duration / (samples - 1) as f64;
    let mut rows: Vec<(f64, [Tracked; 2])> = Vec::with_capacity(samples);
    let mut swaps = 0usize;
    let mut some_invalid = Vec::new();
    let mut none_valid = Vec::new();
    let mut states = Vec::with_capacity(samples);
    for i in 0..samples {
        let t = if i + 1 == samples {
            spec.duration
        } else {
            i as f64 * dt
        };
        let state = spec.hyper_state::<K>(chain, t).map_err(|e| {
            format!(
                "{}: the path's pose at t = {}: {e}",
                crate::escape(&path_path.display().to_string()),
                hmd::files::short_number(t)
            )
        })?;
        states.push((t, state));
    }
    // The whole path in one batch (on all cores; the same results as one call per sample).
    let targets: Vec<_> = states.iter().map(|(_, s)| *s).collect();
    let mut solutions = vec![hmd_runtime::Solution::placeholder(); samples];
    chain.inverse_tracked_many_par(0, &targets, &mut solutions)?;
    for ((t, state), sol) in states.iter().zip(&solutions) {
        let t = *t;
        let scale = tensor_scale(state.tensor());
        let tracked = track(rows.last().map(|(_, p)| p), &sol.branches, dt, scale);
        if let Some((_, p)) = rows.last() {
            if p[0].source != tracked[0].source {
                swaps += 1;
            }
        }
        if tracked.iter().any(|b| !b.valid) {
            some_invalid.push(t);
        }
        if tracked.iter().all(|b| !b.valid) {
            none_valid.push(t);
        }
        rows.push((t, tracked));
    }
    create_out_dir(out, to_stdout)?;

    // CSV.
    let mut csv = String::from("t");
    for b in 0..2 {
        write!(
            csv,
            ",b{b}_source,b{b}_status,b{b}_valid,b{b}_fk_residual,b{b}_error_estimate"
        )
        .ok();
        for j in 1..=3 {
            for base in ["alpha", "d"] {
                for suffix in ["", "_dot", "_ddot", "_dddot"] {
                    write!(csv, ",b{b}_{base}{j}{suffix}").ok();
                }
            }
        }
    }
    csv.push('\n');
    for (t, tr) in &rows {
        csv.push_str(&number(*t));
        for b in tr {
            write!(
                csv,
                ",{},{},{},{},{}",
                b.source,
                b.status.0,
                u8::from(b.valid),
                number(b.fk_residual),
                number(b.error_estimate)
            )
            .ok();
            for q in &b.joints {
                let (a, d) = q.derivatives();
                for v in a.iter().chain(d.iter()) {
                    csv.push(',');
                    csv.push_str(&number(*v));
                }
            }
        }
        csv.push('\n');
    }
    write_csv(&csv, (out, to_stdout), inputs)?;

    // Plots: one file per derivative order, angles above translations.
    let files = ["position", "velocity", "acceleration", "jerk"];
    for (k, name) in files.iter().enumerate() {
        let mut panels = Vec::new();
        for (is_d, base, u) in [(false, "alpha", "rad"), (true, "d", "len")] {
            let mut series = Vec::new();
            for b in 0..2 {
                for j in 0..3 {
                    let points = rows
                        .iter()
                        .map(|(t, tr)| {
                            let (a, d) = tr[b].joints[j].derivatives();
                            (*t, if is_d { d[k] } else { a[k] })
                        })
                        .collect();
                    series.push(Series::line(
                        format!(
                            "{} (branch {b})",
                            derivative_name(&format!("{base}{}", j + 1), k)
                        ),
                        j,
                        b == 1,
                        points,
                    ));
                }
            }
            panels.push(Panel {
                y_label: format!("{} [{}]", derivative_name(base, k), unit(u, k)),
                series,
                legend_lower_left: false,
            });
        }
        let file = out.join(format!("{name}.svg"));
        let title = format!(
            "{}: joint {name} along {} (order-3 hyper-state IK)",
            crate::escape(&robot.name),
            crate::escape(&path_path.display().to_string())
        );
        if !to_stdout {
            let svg = plot(&file, &title, &panels)?;
            write_atomic(&file, svg.as_bytes(), inputs)?;
        }
    }
    if !to_stdout {
        let file = out.join("error.svg");
        let title = format!(
            "{}: estimated error of each branch along {} (log10)",
            crate::escape(&robot.name),
            crate::escape(&path_path.display().to_string())
        );
        let curves = (0..2)
            .map(|b| {
                let points = rows.iter().map(|(t, tr)| (*t, tr[b].error_estimate));
                (format!("branch {b}"), points.collect())
            })
            .collect();
        let panel = error_panel(curves, hmd_runtime::VALID_TOL, spec.duration);
        let svg = plot(&file, &title, &[panel])?;
        write_atomic(&file, svg.as_bytes(), inputs)?;
    }

    let mut s = summary_head(
        (samples, spec.duration),
        (out, to_stdout),
        &FILES[1..6],
        rows.iter()
            .flat_map(|(_, tr)| tr.iter())
            .filter(|b| b.valid)
            .map(|b| b.fk_residual),
        ("branch", "no sample has a valid branch"),
    );
    writeln!(
        s,
        "samples with an invalid branch: {} of {samples}; samples with no valid branch: {} of {samples}",
        some_invalid.len(),
        none_valid.len()
    )
    .ok();
    writeln!(
        s,
        "branch tracking: the IK's branch labels swapped at {swaps} sample(s); columns b0/b1 follow continuity (b*_source names the IK branch)"
    )
    .ok();
    print_summary(&s, to_stdout)?;
    if !some_invalid.is_empty() {
        eprintln!(
            "hmd: warning: {} sample(s) have an invalid branch (see the b*_status columns), first at t = {}",
            some_invalid.len(),
            hmd::files::short_number(some_invalid[0])
        );
    }
    if !none_valid.is_empty() {
        eprintln!(
            "hmd: {} sample(s) have no valid branch, first at t = {} (exit status {EXIT_NO_VALID_BRANCH})",
            none_valid.len(),
            hmd::files::short_number(none_valid[0])
        );
        return Ok(EXIT_NO_VALID_BRANCH);
    }
    Ok(EXIT_OK)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn branch(a: [f64; 3], da: [f64; 3]) -> Branch<K> {
        Branch {
            joints: [0, 1, 2].map(|j| Hmd::from_coefficients([a[j], da[j], 0.0, 0.0], [0.0; 4])),
            status: Status::VALID,
            fk_residual: 0.0,
            error_estimate: 0.0,
        }
    }

    #[test]
    fn tracking_follows_continuity_through_a_label_swap_and_unwraps() {
        let dt = 0.01;
        let b0 = branch([3.1, 0.5, -1.0], [2.0, 0.0, 0.0]);
        let b1 = branch([-1.0, 0.2, 2.0], [0.0, 0.0, 0.0]);
        let first = track(None, &[b0, b1], dt, 1.0);
        assert_eq!(first.map(|t| t.source), [0, 1]);
        // Next sample: the IK returns them in the other order, and joint 1 of the first
        // branch has crossed pi (3.1 + 2 dt = 3.12, then 3.16 - 2 pi after wrapping).
        let n0 = branch([3.16 - TAU, 0.5, -1.0], [2.0, 0.0, 0.0]);
        let n1 = branch([-1.0, 0.2, 2.0], [0.0, 0.0, 0.0]);
        let next = track(Some(&first), &[n1, n0], dt, 1.0);
        assert_eq!(next.map(|t| t.source), [1, 0]);
        assert!(
            (next[0].joints[0].re.c[0] - 3.16).abs() < 1e-12,
            "unwrapped"
        );
        assert!((next[1].joints[2].re.c[0] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn non_finite_candidates_keep_the_labels() {
        let b = branch([0.0; 3], [0.0; 3]);
        let bad = branch([f64::NAN; 3], [0.0; 3]);
        let first = track(None, &[b, b], 0.1, 1.0);
        let next = track(Some(&first), &[bad, bad], 0.1, 1.0);
        assert_eq!(next.map(|t| t.source), [0, 1]);
        assert_eq!(number(1e-20), "1e-20");
        assert_eq!(number(0.25), "0.25");
    }
}
