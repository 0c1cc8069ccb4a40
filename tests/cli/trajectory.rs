//! `hmd trajectory`: the CSV against finite differences, against the path's pose computed
//! here with nalgebra (forward kinematics of each row), and an exactly known motion
//! across alpha = pi (branch tracking and unwrapping).

use crate::common::*;
use hmd_runtime::nalgebra::{Matrix4, Rotation3, Unit, Vector3};
use hmd_runtime::{Hmd, HyperState};
use std::collections::HashMap;
use std::path::Path;

struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| l.split(',').map(|c| c.parse::<f64>().unwrap()).collect())
            .collect();
        Csv { header, rows }
    }
    fn col(&self, name: &str) -> Vec<f64> {
        let i = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{name}"));
        self.rows.iter().map(|r| r[i]).collect()
    }
    fn index(&self) -> HashMap<String, usize> {
        self.header
            .iter()
            .cloned()
            .enumerate()
            .map(|(i, h)| (h, i))
            .collect()
    }
}

fn run(robot: &str, path: &str, samples: usize, name: &str) -> (Csv, std::path::PathBuf) {
    let dir = scratch(name);
    let (code, out, err) = hmd(&[
        "trajectory",
        "--robot",
        robot,
        "--path",
        path,
        "--samples",
        &samples.to_string(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("trajectory.csv"), "{out}");
    (Csv::read(&dir.join("trajectory.csv")), dir)
}

const SUFFIX: [&str; 4] = ["", "_dot", "_ddot", "_dddot"];

/// Quintic (minimum jerk) s(tau).
fn quintic(tau: f64) -> f64 {
    tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau)
}

/// Septic s(tau).
fn septic(tau: f64) -> f64 {
    tau.powi(4) * (35.0 - 84.0 * tau + 70.0 * tau * tau - 20.0 * tau.powi(3))
}

/// The screw motion, as a 4 x 4 matrix computed with nalgebra: rotation by `angle` about
/// the line through `p` along `u`, and translation `distance` along `u`.
fn screw(u: [f64; 3], p: [f64; 3], angle: f64, distance: f64) -> Matrix4<f64> {
    let u = Unit::new_normalize(Vector3::from(u));
    let p = Vector3::from(p);
    let r = Rotation3::from_axis_angle(&u, angle);
    let shift = p - r * p + u.into_inner() * distance;
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r.matrix());
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&shift);
    m
}

/// The pose of forward kinematics of joint values `[alpha, d]` (order 0).
fn start_pose(chain: &hmd_runtime::Chain3C<f64>, joints: [[f64; 2]; 3]) -> Matrix4<f64> {
    let q = joints.map(|[a, d]| Hmd::<f64, 1>::from_dual(a, d));
    HyperState::from_tensor(chain.forward_tensor(&q))
        .unwrap()
        .pose_derivatives()[0]
}

/// examples/paper_screw_path.toml at time t.
fn paper_path_pose(t: f64) -> Matrix4<f64> {
    let s = quintic(t / 2.0);
    screw([0.0, 0.3, 1.0], [0.5, 0.0, 0.2], 0.9 * s, 0.4 * s)
        * start_pose(&paper_chain(), [[0.3, 0.0], [-1.2, 0.1], [0.8, 0.0]])
}

/// examples/skew_screw_path.toml at time t (the second line: direction (1, 1, 0) with
/// moment (0, 0, 0.2) passes through (0.1, -0.1, 0)).
fn skew_path_pose(t: f64) -> Matrix4<f64> {
    let s = septic(t / 1.5);
    screw([0.1, 0.0, 1.0], [0.3, 0.2, 0.0], 0.5 * s, 0.05 * s)
        * screw([1.0, 1.0, 0.0], [0.1, -0.1, 0.0], -0.3 * s, 0.0)
        * start_pose(&skew_chain(), [[0.4, 0.02], [-1.1, 0.05], [0.7, -0.01]])
}

/// Checks a trajectory CSV: both branches valid, every column against the five-point
/// finite difference of the previous one, no jumps, and forward kinematics of every
/// row's joints (order 1) against the independent pose and its central difference.
fn check_csv(
    csv: &Csv,
    chain: &hmd_runtime::Chain3C<f64>,
    pose: &dyn Fn(f64) -> Matrix4<f64>,
    duration: f64,
) {
    let n = csv.rows.len();
    assert_eq!(csv.header.len(), 1 + 2 * (4 + 3 * 8));
    let t = csv.col("t");
    assert_eq!(t[0], 0.0);
    assert_eq!(t[n - 1], duration);
    let dt = t[1] - t[0];
    let ix = csv.index();
    for b in 0..2 {
        assert!(
            csv.col(&format!("b{b}_status")).iter().all(|s| *s == 15.0),
            "branch {b} valid throughout"
        );
        assert!(csv
            .col(&format!("b{b}_fk_residual"))
            .iter()
            .all(|r| *r < 1e-9));
        for j in 1..=3 {
            for base in ["alpha", "d"] {
                for k in 0..3 {
                    let x = csv.col(&format!("b{b}_{base}{j}{}", SUFFIX[k]));
                    let dx = csv.col(&format!("b{b}_{base}{j}{}", SUFFIX[k + 1]));
                    let scale = dx.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                    for i in 2..n - 2 {
                        // Five-point central difference, error dt^4/30 |x^(5)|.
                        let fd =
                            (x[i - 2] - 8.0 * x[i - 1] + 8.0 * x[i + 1] - x[i + 2]) / (12.0 * dt);
                        assert!(
                            (fd - dx[i]).abs() < 1e-3 * scale,
                            "b{b} {base}{j} derivative {k}->{}: t = {}: fd {fd} vs {}",
                            k + 1,
                            t[i],
                            dx[i]
                        );
                    }
                    // Continuity (no jumps between branches or by 2 pi).
                    for i in 1..n {
                        assert!(
                            (x[i] - x[i - 1]).abs() < 10.0 * dt * scale,
                            "jump in b{b} {base}{j}"
                        );
                    }
                }
            }
        }
        for (i, row) in csv.rows.iter().enumerate() {
            let q =
                |j: usize, base: &str, k: usize| row[ix[&format!("b{b}_{base}{j}{}", SUFFIX[k])]];
            let joints = [1, 2, 3].map(|j| {
                Hmd::<f64, 2>::from_derivatives(
                    [q(j, "alpha", 0), q(j, "alpha", 1)],
                    [q(j, "d", 0), q(j, "d", 1)],
                )
            });
            let g = HyperState::from_tensor(chain.forward_tensor(&joints))
                .unwrap()
                .pose_derivatives();
            let expect = pose(t[i]);
            assert!((g[0] - expect).abs().max() < 1e-9, "t = {}: pose", t[i]);
            let h = 1e-5;
            let (ta, tb) = ((t[i] - h).max(0.0), (t[i] + h).min(duration));
            let dg = (pose(tb) - pose(ta)) / (tb - ta);
            let e = (g[1] - dg).abs().max();
            assert!(e < 1e-5, "t = {}: velocity {e}", t[i]);
        }
    }
}

#[test]
fn paper_path_csv_matches_fk_and_finite_differences() {
    let n = 101;
    let (csv, dir) = run(
        "examples/paper_arm.toml",
        "examples/paper_screw_path.toml",
        n,
        "paper_path",
    );
    assert_eq!(csv.rows.len(), n);
    check_csv(&csv, &paper_chain(), &paper_path_pose, 2.0);
    for f in ["position", "velocity", "acceleration", "jerk"] {
        let svg = std::fs::read_to_string(dir.join(format!("{f}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<polyline"),
            "{f}.svg"
        );
        assert!(svg.contains("alpha1") && svg.contains("branch 1"));
    }
}

#[test]
fn skew_path_csv_matches_fk_and_finite_differences() {
    let (csv, _) = run(
        "examples/skew_arm.toml",
        "examples/skew_screw_path.toml",
        61,
        "skew_path",
    );
    check_csv(&csv, &skew_chain(), &skew_path_pose, 1.5);
}

#[test]
fn motion_about_joint_1_crosses_pi_continuously() {
    // A screw about joint 1's own line: the exact solution is alpha1 = 3 + 0.5 s(t),
    // d1 = 0.1 + 0.2 s(t), other joints fixed; alpha1 passes pi at s = 0.283.
    let dir = scratch("about_joint_1_in");
    let path = dir.join("p.toml");
    std::fs::write(
        &path,
        "duration = 1.0\ntime_law = \"cubic\"\n[start]\njoints = [[3.0, 0.1], [-1.2, 0.1], [0.8, 0.0]]\n\
         [[screw]]\ndirection = [1.0, 0.0, 0.0]\nmoment = [0.0, 0.0, 1.0]\nangle = 0.5\ndistance = 0.2\n",
    )
    .unwrap();
    let n = 41;
    let (csv, _) = run(
        "examples/paper_arm.toml",
        path.to_str().unwrap(),
        n,
        "about_joint_1",
    );
    let t = csv.col("t");
    // The tracked branch that starts at the given joints.
    let b = (0..2)
        .find(|b| angle_distance(csv.col(&format!("b{b}_alpha1"))[0], 3.0) < 1e-9)
        .expect("one branch starts at the start joints");
    let a1 = csv.col(&format!("b{b}_alpha1"));
    let a1d = csv.col(&format!("b{b}_alpha1_dot"));
    let a1dd = csv.col(&format!("b{b}_alpha1_ddot"));
    let a1ddd = csv.col(&format!("b{b}_alpha1_dddot"));
    let d1 = csv.col(&format!("b{b}_d1"));
    let a2 = csv.col(&format!("b{b}_alpha2"));
    let shift = a1[0] - 3.0; // a multiple of 2 pi
    for i in 0..n {
        let tau = t[i];
        let s = tau * tau * (3.0 - 2.0 * tau);
        let (s1, s2, s3) = (6.0 * tau - 6.0 * tau * tau, 6.0 - 12.0 * tau, -12.0);
        assert!(
            (a1[i] - shift - (3.0 + 0.5 * s)).abs() < 1e-9,
            "t = {tau}: alpha1 {}",
            a1[i]
        );
        assert!((a1d[i] - 0.5 * s1).abs() < 1e-9);
        assert!((a1dd[i] - 0.5 * s2).abs() < 1e-8);
        assert!((a1ddd[i] - 0.5 * s3).abs() < 1e-7);
        assert!((d1[i] - (0.1 + 0.2 * s)).abs() < 1e-9);
        assert!(angle_distance(a2[i], -1.2) < 1e-9);
    }
    assert!(
        a1[n - 1] - shift > std::f64::consts::PI,
        "the motion crosses pi"
    );
}

#[test]
fn trajectory_input_errors() {
    let dir = scratch("trajectory_errors");
    let o = dir.to_str().unwrap();
    let (code, _, err) = hmd(&[
        "trajectory",
        "--robot",
        "examples/paper_arm.toml",
        "--path",
        "examples/paper_screw_path.toml",
        "--samples",
        "1",
        "--out",
        o,
    ]);
    assert_eq!(code, 64);
    assert!(err.contains("--samples"), "{err}");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "duration = 1.0\n[[screw]]\ndirection = [0, 0, 1]\npoint = [0, 0]\nangle = 1\n",
    )
    .unwrap();
    let b = bad.to_str().unwrap();
    let (code, _, err) = hmd(&[
        "trajectory",
        "--robot",
        "examples/paper_arm.toml",
        "--path",
        b,
        "--out",
        o,
    ]);
    assert_eq!(code, 65);
    assert!(
        err.contains(&format!("{b}:4:9: screw 1: point: needs 3 components")),
        "{err}"
    );
}
