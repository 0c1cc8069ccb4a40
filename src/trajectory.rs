//! `hmd trajectory`: order-3 IK along a path, branch tracking, CSV and SVG plots.

use crate::output::{angle_distance, derivative_name, print, unit, CliResult};
use crate::plot::{plot, Panel, Series};
use hmd::files::path::PathSpec;
use hmd::files::Robot;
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
fn track(prev: Option<&[Tracked; 2]>, cand: &[Branch<K>; 2], dt: f64) -> [Tracked; 2] {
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
fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Runs the command.
pub fn run(robot_path: &Path, path_path: &Path, samples: usize, out: &Path) -> CliResult {
    let robot = Robot::from_file(robot_path)?;
    let chain = robot.chain()?;
    let spec = PathSpec::from_file(path_path)?;
    if !(2..=MAX_SAMPLES).contains(&samples) {
        return Err(format!("--samples must be between 2 and {MAX_SAMPLES}, got {samples}").into());
    }
    std::fs::create_dir_all(out)
        .map_err(|e| format!("cannot create the directory {}: {e}", out.display()))?;

    let dt = spec.duration / (samples - 1) as f64;
    let mut rows: Vec<(f64, [Tracked; 2])> = Vec::with_capacity(samples);
    let mut swaps = 0usize;
    let mut invalid = Vec::new();
    for i in 0..samples {
        let t = if i + 1 == samples {
            spec.duration
        } else {
            i as f64 * dt
        };
        let state = spec
            .hyper_state::<K>(&chain, t)
            .map_err(|e| format!("{}: the path's pose at t = {t}: {e}", path_path.display()))?;
        let sol = chain.inverse(&state);
        let tracked = track(rows.last().map(|(_, p)| p), &sol.branches, dt);
        if let Some((_, p)) = rows.last() {
            if p[0].source != tracked[0].source {
                swaps += 1;
            }
        }
        if tracked.iter().any(|b| !b.status.is_valid()) {
            invalid.push(t);
        }
        rows.push((t, tracked));
    }

    // CSV.
    let mut csv = String::from("t");
    for b in 0..2 {
        write!(
            csv,
            ",b{b}_source,b{b}_status,b{b}_fk_residual,b{b}_error_estimate"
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
                ",{},{},{},{}",
                b.source,
                b.status.0,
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
    let csv_path = out.join("trajectory.csv");
    std::fs::write(&csv_path, csv)
        .map_err(|e| format!("cannot write {}: {e}", csv_path.display()))?;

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
                    series.push(Series {
                        name: format!(
                            "{} (branch {b})",
                            derivative_name(&format!("{base}{}", j + 1), k)
                        ),
                        color: j,
                        light: b == 1,
                        points,
                    });
                }
            }
            panels.push(Panel {
                y_label: format!("{} [{}]", derivative_name(base, k), unit(u, k)),
                series,
            });
        }
        let file = out.join(format!("{name}.svg"));
        let title = format!(
            "{}: joint {name} along {} (order-3 hyper-state IK)",
            robot.name,
            path_path.display()
        );
        plot(&file, &title, &panels)?;
    }

    let worst = rows
        .iter()
        .flat_map(|(_, tr)| tr.iter())
        .filter(|b| b.status.is_valid())
        .map(|b| b.fk_residual)
        .fold(0.0f64, f64::max);
    let mut s = format!(
        "{} samples over {} s: wrote {}, and position.svg, velocity.svg, acceleration.svg, jerk.svg in {}\n",
        samples,
        spec.duration,
        csv_path.display(),
        out.display()
    );
    writeln!(
        s,
        "largest forward-kinematics residual of a valid branch: {worst:.3e}"
    )
    .ok();
    writeln!(
        s,
        "branch tracking: the IK's branch labels swapped at {swaps} sample(s); columns b0/b1 follow continuity (b*_source names the IK branch)"
    )
    .ok();
    print(&s)?;
    if !invalid.is_empty() {
        eprintln!(
            "hmd: warning: {} sample(s) have an invalid branch (see the b*_status columns), first at t = {}",
            invalid.len(),
            invalid[0]
        );
    }
    Ok(0)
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
        let first = track(None, &[b0, b1], dt);
        assert_eq!(first.map(|t| t.source), [0, 1]);
        // Next sample: the IK returns them in the other order, and joint 1 of the first
        // branch has crossed pi (3.1 + 2 dt = 3.12, then 3.16 - 2 pi after wrapping).
        let n0 = branch([3.16 - TAU, 0.5, -1.0], [2.0, 0.0, 0.0]);
        let n1 = branch([-1.0, 0.2, 2.0], [0.0, 0.0, 0.0]);
        let next = track(Some(&first), &[n1, n0], dt);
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
        let first = track(None, &[b, b], 0.1);
        let next = track(Some(&first), &[bad, bad], 0.1);
        assert_eq!(next.map(|t| t.source), [0, 1]);
        assert_eq!(number(1e-20), "1e-20");
        assert_eq!(number(0.25), "0.25");
    }
}
