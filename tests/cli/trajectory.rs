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
            // An empty field (an `*_exceeded` not checked) reads as NaN.
            .map(|l| {
                l.split(',')
                    .map(|c| {
                        if c.is_empty() {
                            f64::NAN
                        } else {
                            c.parse::<f64>().unwrap()
                        }
                    })
                    .collect()
            })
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
    assert_eq!(csv.header.len(), 1 + 2 * (5 + 3 * 8));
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
        assert!(
            csv.col(&format!("b{b}_valid")).iter().all(|s| *s == 1.0),
            "branch {b}: the valid column"
        );
        // The estimate is below the validity tolerance where the branch is valid.
        assert!(csv
            .col(&format!("b{b}_error_estimate"))
            .iter()
            .all(|e| *e <= 1e-9));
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
    // error.svg: both branches' log10 error and the tolerance, dashed (many segments).
    let svg = std::fs::read_to_string(dir.join("error.svg")).unwrap();
    assert!(
        svg.contains("log10 estimated error (branch 0)"),
        "error.svg"
    );
    assert!(svg.contains("log10 estimated error (branch 1)"));
    assert!(svg.contains("validity tolerance 1e-9"));
    assert!(svg.matches("<polyline").count() > 10, "a dashed line");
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

// ---- OPW arms ----

/// The KUKA KR 6 R700 sixx built from its published parameters (tests/cli/opw.rs), not
/// from the robot file.
fn kuka() -> hmd_runtime::OpwArm<f64> {
    crate::opw::shipped()
        .into_iter()
        .find(|(f, _)| f.contains("kuka"))
        .unwrap()
        .1
}

/// examples/kuka_kr6_path.toml's start joints.
const KUKA_START: [f64; 6] = [0.3, -1.2, 0.7, 0.2, 0.9, -1.1];

/// examples/kuka_kr6_path.toml at time t, with nalgebra: a turn of 0.8 s about the base z
/// axis after a shift of -0.1118 s along (0.894, 0, -0.447), s minimum jerk over 2 s,
/// applied to the forward kinematics of the start joints (order 0).
fn kuka_path_pose(t: f64) -> Matrix4<f64> {
    kuka_shifted_path(t, -0.1118033988749895)
}

/// The same path with the shift `distance` instead.
fn kuka_shifted_path(t: f64, distance: f64) -> Matrix4<f64> {
    let s = quintic(t / 2.0);
    let start = kuka().forward(&KUKA_START.map(Hmd::<f64, 1>::constant));
    let along = [0.894427190999916, 0.0, -0.447213595499958];
    screw([0.0, 0.0, 1.0], [0.0; 3], 0.8 * s, 0.0)
        * screw(along, [0.0; 3], 0.0, distance * s)
        * start.pose_derivatives()[0]
}

/// The order-0 IK of a pose with hmd-runtime (the angles of `slot`), or None if invalid.
fn order0(arm: &hmd_runtime::OpwArm<f64>, pose: &Matrix4<f64>, slot: usize) -> Option<[f64; 6]> {
    let state = HyperState::<1>::from_homogeneous(pose).unwrap();
    let b = arm.inverse(&state).branches[slot];
    b.status.is_valid().then(|| b.joints.map(|j| j.re.c[0]))
}

fn run_opw(
    robot: &str,
    path: &str,
    samples: usize,
    name: &str,
    extra: &[&str],
) -> (i32, String, String, std::path::PathBuf) {
    let dir = scratch(name);
    let mut args = vec!["trajectory", "--robot", robot, "--path", path, "--samples"];
    let n = samples.to_string();
    args.push(&n);
    args.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    args.extend_from_slice(extra);
    let (code, out, err) = hmd(&args);
    (code, out, err, dir)
}

/// The KUKA along `path` with `--branch slot`: exit status `want`, the slot named in the
/// summary; (stdout, CSV).
fn run_slot(path: &str, samples: usize, name: &str, slot: usize, want: i32) -> (String, Csv) {
    let s = slot.to_string();
    let robot = "examples/kuka_kr6_r700_sixx.toml";
    let (code, out, err, dir) = run_opw(robot, path, samples, name, &["--branch", &s]);
    assert_eq!(code, want, "{out}\n{err}");
    let configuration = [
        "shoulder front, elbow up, no wrist flip",
        "",
        "",
        "shoulder front, elbow down, wrist flip",
    ][slot];
    assert!(
        out.contains(&format!(
            "slot {slot} ({configuration}), given with --branch"
        )),
        "{out}"
    );
    (out, Csv::read(&dir.join("trajectory.csv")))
}

const OPW_SUFFIX: [&str; 4] = ["", "_dot", "_ddot", "_dddot"];

/// The joint jets of a row (order 3).
fn opw_row(csv: &Csv, i: usize) -> [Hmd<f64, 4>; 6] {
    let ix = csv.index();
    core::array::from_fn(|j| {
        let c = OPW_SUFFIX.map(|s| csv.rows[i][ix[&format!("theta{}{s}", j + 1)]]);
        Hmd::from_derivatives(c, [0.0; 4])
    })
}

/// The OPW CSV's `error_estimate` column: the running error bound of
/// `OpwArm::inverse_tracked` (the followed slot's), infinite where the sample is not
/// REACHABLE and FINITE, and consistent with `status` and `valid` (status 15 exactly
/// when the bound is at most 1e-9; valid only then). Where the sample is valid by the
/// conditioning rule too (`50 eps / m^4` at order 3 with `m = min(arm, arm wrist)` from
/// the CSV's conditioning columns, at most 1e-9), the running bound is at most 1e-9 as
/// well: it accepts what the rule accepts.
fn opw_error_estimate_is_consistent(csv: &Csv) {
    let (status, valid, e) = (
        csv.col("status"),
        csv.col("valid"),
        csv.col("error_estimate"),
    );
    let (arm, wrist) = (csv.col("arm_conditioning"), csv.col("wrist_conditioning"));
    for i in 0..e.len() {
        let bits = status[i] as u32;
        if bits & 9 != 9 {
            assert_eq!(e[i], f64::INFINITY, "row {i}");
            continue;
        }
        assert!(e[i] >= 0.0, "row {i}: estimate {}", e[i]);
        let m = arm[i].min(arm[i] * wrist[i]);
        let rule = 50.0 * f64::EPSILON / m.powi(4);
        if rule <= 1e-9 {
            assert!(
                e[i] <= 1e-9,
                "row {i}: rule {rule:e}, running bound {:e}",
                e[i]
            );
        }
        assert_eq!(
            bits == 15,
            e[i] <= 1e-9,
            "row {i}: status {bits}, estimate {}",
            e[i]
        );
        if valid[i] == 1.0 {
            assert!(e[i] <= 1e-9, "row {i}");
        }
    }
}

#[test]
fn opw_path_fk_equals_the_path_and_rates_match_order_0_solves() {
    let n = 81;
    let (code, out, err, dir) = run_opw(
        "examples/kuka_kr6_r700_sixx.toml",
        "examples/kuka_kr6_path.toml",
        n,
        "opw_path",
        &[],
    );
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(
        out.contains("followed branch: slot 0 (shoulder front, elbow up, no wrist flip)"),
        "{out}"
    );
    assert!(
        out.contains("samples where the followed branch is not valid: 0 of 81"),
        "{out}"
    );
    assert!(out.contains("velocity limits: within"), "{out}");
    let csv = Csv::read(&dir.join("trajectory.csv"));
    assert_eq!(csv.rows.len(), n);
    assert_eq!(csv.header.len(), 8 + 6 * 4 + 6 * 4);
    opw_error_estimate_is_consistent(&csv);
    let svg = std::fs::read_to_string(dir.join("error.svg")).unwrap();
    assert!(
        svg.contains("<polyline")
            && svg.contains("log10 estimated error (slot 0)")
            && svg.contains("validity tolerance 1e-9"),
        "error.svg"
    );
    let t = csv.col("t");
    let arm = kuka();
    assert!(csv.col("valid").iter().all(|v| *v == 1.0));
    assert!(csv.col("slot").iter().all(|v| *v == 0.0));
    // Starts at the start joints exactly (unwrapped to them).
    let first = opw_row(&csv, 0);
    for j in 0..6 {
        assert!(
            (first[j].re.c[0] - KUKA_START[j]).abs() < 1e-12,
            "joint {}",
            j + 1
        );
    }
    let (h, h2) = (1e-5, 1e-4);
    for (i, &ti) in t.iter().enumerate() {
        let q = opw_row(&csv, i);
        // FK of the result (order 3) against the pose and its central differences.
        let g = arm.forward(&q).pose_derivatives();
        let p = |x: f64| kuka_path_pose(x);
        assert!((g[0] - p(ti)).abs().max() < 1e-12, "t = {}: pose", ti);
        let dg = (p(ti + h) - p(ti - h)) / (2.0 * h);
        assert!((g[1] - dg).abs().max() < 1e-8, "t = {}: pose velocity", ti);
        let ddg = (p(ti + h2) - 2.0 * p(ti) + p(ti - h2)) / (h2 * h2);
        assert!(
            (g[2] - ddg).abs().max() < 1e-5,
            "t = {}: pose acceleration",
            ti
        );
        // Joint rates against central differences of order-0 solves of the same slot.
        let (a, b, c) = (
            order0(&arm, &p(ti - h), 0).unwrap(),
            order0(&arm, &p(ti + h), 0).unwrap(),
            order0(&arm, &p(ti), 0).unwrap(),
        );
        let (a2, b2) = (
            order0(&arm, &p(ti - h2), 0).unwrap(),
            order0(&arm, &p(ti + h2), 0).unwrap(),
        );
        // Jerk: five order-0 solves, (q(2h) - 2 q(h) + 2 q(-h) - q(-2h)) / (2 h^3).
        let h3 = 2e-3;
        let s3 = [-2.0, -1.0, 1.0, 2.0].map(|s| order0(&arm, &p(ti + s * h3), 0).unwrap());
        let wrap = |x: f64| x - std::f64::consts::TAU * (x / std::f64::consts::TAU).round();
        for j in 0..6 {
            let jerk = (wrap(s3[3][j] - s3[0][j]) - 2.0 * wrap(s3[2][j] - s3[1][j]))
                / (2.0 * h3 * h3 * h3);
            let d3 = q[j].re.derivatives()[3];
            assert!(
                (jerk - d3).abs() < 1e-4 * d3.abs().max(1.0),
                "t = {ti}: theta{}''' fd {jerk} vs {d3}",
                j + 1
            );
            assert!(angle_distance(c[j], q[j].re.c[0]) < 1e-12);
            let v = wrap(b[j] - a[j]) / (2.0 * h);
            let d = q[j].re.derivatives();
            assert!(
                (v - d[1]).abs() < 1e-7,
                "t = {}: theta{}' fd {v} vs {}",
                ti,
                j + 1,
                d[1]
            );
            let acc = (wrap(b2[j] - c[j]) - wrap(c[j] - a2[j])) / (h2 * h2);
            assert!(
                (acc - d[2]).abs() < 1e-4,
                "t = {}: theta{}'' fd {acc} vs {}",
                ti,
                j + 1,
                d[2]
            );
        }
    }
    for f in ["position", "velocity", "acceleration", "jerk", "limits"] {
        let svg = std::fs::read_to_string(dir.join(format!("{f}.svg"))).unwrap();
        assert!(
            svg.contains("<polyline") && svg.contains("theta6"),
            "{f}.svg"
        );
    }
    // The KR6's velocity limits (6 to 11 rad/s) are far beyond this path's rates (below
    // 0.7 rad/s): not drawn, said in the title; its joint-1 position limits (+-2.97 rad)
    // are drawn, joint 6's (+-6.1 rad) are not.
    let svg = std::fs::read_to_string(dir.join("velocity.svg")).unwrap();
    assert!(svg.contains("limits beyond 3x the curves not drawn: see limits.svg"));
    assert!(!svg.contains("limits</text>"), "no limit line");
    assert!(!svg.contains("<circle"), "no sample beyond a limit");
    let svg = std::fs::read_to_string(dir.join("position.svg")).unwrap();
    assert!(svg.contains("theta1 limits") && !svg.contains("theta6 limits"));
}

#[test]
fn opw_limits_exceeded_where_a_tiny_limit_forces_it() {
    let dir = scratch("opw_limits_in");
    let text = std::fs::read_to_string(root().join("examples/kuka_kr6_r700_sixx.toml")).unwrap();
    let v = text.lines().find(|l| l.starts_with("velocity = ")).unwrap();
    // Joint 1 at most 0.5 rad/s (it reaches about 0.67), the others unlimited in practice;
    // a jerk limit of 1e6 that is never reached.
    let robot = dir.join("kr6_slow.toml");
    std::fs::write(
        &robot,
        text.replace(
            v,
            "velocity = [0.5, 100, 100, 100, 100, 100]\njerk = [1e6, 1e6, 1e6, 1e6, 1e6, 1e6]",
        ),
    )
    .unwrap();
    let n = 81;
    let (code, out, err, out_dir) = run_opw(
        robot.to_str().unwrap(),
        "examples/kuka_kr6_path.toml",
        n,
        "opw_limits",
        &[],
    );
    assert_eq!(code, 3, "{out}\n{err}");
    assert!(err.contains("exit status 3"), "{err}");
    let csv = Csv::read(&out_dir.join("trajectory.csv"));
    let t = csv.col("t");
    let flags = csv.col("theta1_velocity_exceeded");
    let arm = kuka();
    let h = 1e-5;
    let mut over = 0;
    for i in 0..n {
        // The reference: central differences of order-0 solves.
        let a = order0(&arm, &kuka_path_pose(t[i] - h), 0).unwrap();
        let b = order0(&arm, &kuka_path_pose(t[i] + h), 0).unwrap();
        let v = ((b[0] - a[0]) / (2.0 * h)).abs();
        if v > 0.5 + 1e-6 {
            assert_eq!(flags[i], 1.0, "t = {}: |theta1'| = {v}", t[i]);
            over += 1;
        } else if v < 0.5 - 1e-6 {
            assert_eq!(flags[i], 0.0, "t = {}: |theta1'| = {v}", t[i]);
        }
    }
    assert!(over > 5 && over < n - 5, "{over} samples over the limit");
    assert_eq!(flags.iter().filter(|f| **f == 1.0).count(), over);
    for j in 2..=6 {
        assert!(csv
            .col(&format!("theta{j}_velocity_exceeded"))
            .iter()
            .all(|f| *f == 0.0));
    }
    for j in 1..=6 {
        assert!(csv
            .col(&format!("theta{j}_jerk_exceeded"))
            .iter()
            .all(|f| *f == 0.0));
        // No acceleration limits in the file: not checked, an empty field (not 0).
        assert!(csv
            .col(&format!("theta{j}_acceleration_exceeded"))
            .iter()
            .all(|f| f.is_nan()));
    }
    assert!(
        out.contains(&format!(
            "velocity limits: EXCEEDED at {over} of {n} samples: joint 1 at {over} (first t = "
        )),
        "{out}"
    );
    assert!(out.contains("jerk limits: within"), "{out}");
    assert!(out.contains("acceleration limits: none given"), "{out}");
    let svg = std::fs::read_to_string(out_dir.join("velocity.svg")).unwrap();
    // Joint 1's limit (0.5) is drawn, the others (100) are not.
    assert!(svg.contains("theta1&apos; limits") || svg.contains("theta1' limits"));
    assert!(!svg.contains("theta2&apos; limits") && !svg.contains("theta2' limits"));
    assert_eq!(
        svg.matches("<circle").count(),
        over + 1,
        "one mark per sample, and the legend's"
    );
    let svg = std::fs::read_to_string(out_dir.join("limits.svg")).unwrap();
    assert!(
        svg.contains("velocity limit") && svg.contains("jerk limit") && svg.contains("<circle")
    );
}

#[test]
fn opw_path_out_of_reach_is_not_valid_and_exits_2() {
    let dir = scratch("opw_reach_in");
    let text = std::fs::read_to_string(root().join("examples/kuka_kr6_path.toml")).unwrap();
    // Away from the base instead: the elbow stretches out before t = 2.
    let path = dir.join("far.toml");
    std::fs::write(
        &path,
        text.replace("distance = -0.1118", "distance = 0.1118"),
    )
    .unwrap();
    let (out, csv) = run_slot(path.to_str().unwrap(), 41, "opw_reach", 0, 2);
    let (status, valid, res) = (csv.col("status"), csv.col("valid"), csv.col("fk_residual"));
    opw_error_estimate_is_consistent(&csv);
    // The estimate grows as the elbow stretches out: the last valid sample's is above the
    // first's, and some sample is not valid because of it (reachable, estimate > 1e-9).
    let e = csv.col("error_estimate");
    let last_valid = valid.iter().rposition(|v| *v == 1.0).unwrap();
    assert!(e[last_valid] > 10.0 * e[0], "{} vs {}", e[last_valid], e[0]);
    assert!(
        (0..e.len()).any(|i| status[i] as u32 & 9 == 9 && e[i] > 1e-9 && valid[i] == 0.0),
        "{e:?}"
    );
    let arm = kuka();
    let t = csv.col("t");
    let mut invalid = 0;
    for i in 0..t.len() {
        // valid is 1 exactly when every status bit is set and the FK residual is small.
        assert_eq!(
            valid[i] == 1.0,
            status[i] == 15.0 && res[i] <= 1e-6,
            "t = {}",
            t[i]
        );
        // Independently: the order-0 IK of the pose has a valid slot 0 where valid is 1.
        if valid[i] == 1.0 {
            assert!(order0(&arm, &kuka_shifted_path(t[i], 0.1118033988749895), 0).is_some());
        } else {
            invalid += 1;
        }
    }
    assert!(invalid > 0 && valid[0] == 1.0);
    assert!(
        out.contains(&format!(
            "samples where the followed branch is not valid: {invalid} of 41"
        )),
        "{out}"
    );
    // A sample that is not valid is not checked: empty fields, not 0 ("within"); a valid
    // one has 0 or 1 where the robot file gives a finite limit (its position and velocity
    // limits), empty elsewhere.
    for (i, v) in valid.iter().enumerate() {
        for (h, c) in csv.index().iter().filter(|(h, _)| h.ends_with("_exceeded")) {
            let x = csv.rows[i][*c];
            let limited = h.ends_with("_position_exceeded") || h.ends_with("_velocity_exceeded");
            if *v == 1.0 && limited {
                assert!(x == 0.0 || x == 1.0, "t = {}: {h} = {x}", t[i]);
            } else {
                assert!(x.is_nan(), "t = {}: {h} = {x}", t[i]);
            }
        }
    }
}

#[test]
fn opw_other_slot_and_start_errors() {
    // --branch 3 (shoulder front, elbow down, wrist flip): FK still the path.
    let (_, csv) = run_slot("examples/kuka_kr6_path.toml", 21, "opw_slot3", 3, 0);
    assert!(csv.col("slot").iter().all(|s| *s == 3.0));
    let t = csv.col("t");
    let arm = kuka();
    for (i, &ti) in t.iter().enumerate() {
        assert_eq!(csv.col("valid")[i], 1.0);
        let g = arm.forward(&opw_row(&csv, i)).pose_derivatives();
        assert!((g[0] - kuka_path_pose(ti)).abs().max() < 1e-12);
        let other = opw_row(&csv, i);
        let c = order0(&arm, &kuka_path_pose(ti), 3).unwrap();
        for j in 0..6 {
            assert!(angle_distance(c[j], other[j].re.c[0]) < 1e-12);
        }
    }
    // A 3C path start on an OPW arm, an OPW start on a 3C chain (errors naming the file),
    // --branch on a 3C chain and out of range (usage errors).
    let (kr6, arm) = (
        "examples/kuka_kr6_r700_sixx.toml",
        "examples/paper_arm.toml",
    );
    let (kr6_path, arm_path) = (
        "examples/kuka_kr6_path.toml",
        "examples/paper_screw_path.toml",
    );
    let cases: [(&str, &str, &[&str], i32, &str); 4] = [
        (
            kr6,
            arm_path,
            &[],
            65,
            "examples/paper_screw_path.toml: start: joints: 3 pairs",
        ),
        (
            arm,
            kr6_path,
            &[],
            65,
            "start: joints: 6 angles are for an OPW arm",
        ),
        (
            arm,
            arm_path,
            &["--branch", "1"],
            64,
            "--branch selects an OPW arm",
        ),
        (kr6, kr6_path, &["--branch", "8"], 64, "--branch"),
    ];
    for (i, (robot, path, extra, want, message)) in cases.into_iter().enumerate() {
        let (code, _, err, dir) = run_opw(robot, path, 5, &format!("opw_errors_{i}"), extra);
        assert_eq!(code, want, "{robot} {path} {extra:?}: {err}");
        assert!(err.contains(message), "{err}");
        assert!(!dir.join("trajectory.csv").exists());
    }
}

#[test]
fn opw_summary_says_when_no_limits_are_given() {
    // Without [limits] (or with only infinite ones) the summary printed per quantity what
    // reads as a check; now it says that nothing was checked.
    let dir = scratch("opw_no_limits_files");
    let text = std::fs::read_to_string(root().join("examples/kuka_kr6_r700_sixx.toml")).unwrap();
    let cut = text.find("[limits]").unwrap();
    let none = dir.join("none.toml");
    std::fs::write(&none, &text[..cut]).unwrap();
    let empty = dir.join("empty.toml");
    std::fs::write(&empty, format!("{}[limits]\n", &text[..cut])).unwrap();
    let path = "examples/kuka_kr6_path.toml";
    for robot in [&none, &empty] {
        let (code, out, err, out_dir) =
            run_opw(robot.to_str().unwrap(), path, 21, "opw_no_limits", &[]);
        assert_eq!(code, 0, "{err}");
        // Nothing checked: every *_exceeded field empty (it was 0, which reads as within).
        let csv = Csv::read(&out_dir.join("trajectory.csv"));
        let cols: Vec<usize> = csv
            .index()
            .iter()
            .filter(|(h, _)| h.ends_with("_exceeded"))
            .map(|(_, c)| *c)
            .collect();
        assert_eq!(cols.len(), 24);
        assert!(csv.rows.iter().all(|r| cols.iter().all(|c| r[*c].is_nan())));
        assert!(
            out.contains("joint limits: none given (the robot file has no [limits], or an empty one): not checked"),
            "{out}"
        );
        assert!(!out.contains("within"), "{out}");
        assert!(!out.contains("velocity limits"), "{out}");
    }
    // Infinite velocity limits for every joint: not checked either, the positions are.
    let inf = dir.join("inf.toml");
    let velocity = text.lines().find(|l| l.starts_with("velocity = ")).unwrap();
    std::fs::write(
        &inf,
        text.replacen(velocity, "velocity = [inf, inf, inf, inf, inf, inf]", 1),
    )
    .unwrap();
    let (code, out, err, out_dir) = run_opw(inf.to_str().unwrap(), path, 21, "opw_inf_limits", &[]);
    assert_eq!(code, 0, "{err}");
    let csv = Csv::read(&out_dir.join("trajectory.csv"));
    for j in 1..=6 {
        let v = csv.col(&format!("theta{j}_velocity_exceeded"));
        let p = csv.col(&format!("theta{j}_position_exceeded"));
        assert!(v.iter().all(|x| x.is_nan()) && p.iter().all(|x| *x == 0.0));
    }
    // No finite rate limit, so no ratio plot (it drew curves of 0).
    assert!(!out_dir.join("limits.svg").exists(), "{out}");
    assert!(!out.contains("limits.svg"), "{out}");
    assert!(
        out.contains("velocity limits: none finite (inf for every joint): not checked"),
        "{out}"
    );
    assert!(
        out.contains("position limits: within at every valid sample"),
        "{out}"
    );
}
