//! `hmd solve`, `hmd fk`, `hmd check`.

use crate::output::{derivative_table, fig2_form, print, vec3, with_k, CliResult};
use hmd::files::{HmdJson, JointsFile, Robot, TargetFile};
use hmd_runtime::{Chain3C, HyperState, AXIS_PARALLEL_TOL};
use serde::Serialize;
use std::path::Path;

#[derive(Serialize)]
struct BranchJson {
    status: u32,
    valid: bool,
    fk_residual: f64,
    /// Estimated relative error of the least accurate coefficient (null when not finite).
    error_estimate: Option<f64>,
    joints: Vec<HmdJson>,
}

#[derive(Serialize)]
struct SolveJson {
    order: usize,
    branches: Vec<BranchJson>,
}

fn chain(robot: &Robot) -> Result<Chain3C<f64>, Box<dyn std::error::Error>> {
    Ok(robot.chain()?)
}

fn solve_k<const K: usize>(robot: &Robot, target: &TargetFile, json: bool) -> CliResult {
    let chain = chain(robot)?;
    let state: HyperState<K> = target.hyper_state::<K>()?;
    let solution = chain.inverse(&state);
    let any_valid = solution.valid().next().is_some();
    let code = if any_valid { 0 } else { 2 };
    if json {
        let out = SolveJson {
            order: K - 1,
            branches: solution
                .branches
                .iter()
                .map(|b| BranchJson {
                    status: b.status.0,
                    valid: b.status.is_valid(),
                    fk_residual: b.fk_residual,
                    error_estimate: b.error_estimate.is_finite().then_some(b.error_estimate),
                    joints: b.joints.iter().map(HmdJson::from_hmd).collect(),
                })
                .collect(),
        };
        print(&(serde_json::to_string_pretty(&out)? + "\n"))?;
        return Ok(code);
    }
    let mut s = format!(
        "robot {}, target {} (order {})\n\n",
        robot.name,
        target.file,
        K - 1
    );
    for (b, branch) in solution.branches.iter().enumerate() {
        s.push_str(&format!(
            "Branch {b}{}\n",
            if b == 0 { " (primary solution)" } else { "" }
        ));
        s.push_str(&format!(
            "  status: {}{}\n",
            branch.status,
            match branch.status.check() {
                Ok(()) => ", valid".to_string(),
                Err(e) => format!(", NOT valid: {e}"),
            }
        ));
        s.push_str(&format!(
            "  forward-kinematics residual: {:.3e}\n",
            branch.fk_residual
        ));
        s.push_str(&format!(
            "  estimated relative error (least accurate coefficient): {:.3e}\n",
            branch.error_estimate
        ));
        s.push_str(&fig2_form(&branch.joints));
        s.push_str(&derivative_table(&branch.joints, &|_, _, _| false));
        s.push('\n');
    }
    s.push_str("Angles in rad, translations in the robot file's length unit, time in s.\n");
    print(&s)?;
    if !any_valid {
        eprintln!("hmd: no valid branch for this target (see the status lines)");
    }
    Ok(code)
}

/// `hmd solve`.
pub fn solve(robot: &Path, target: &Path, json: bool) -> CliResult {
    let robot = Robot::from_file(robot)?;
    let target = TargetFile::from_file(target)?;
    with_k!(target.order, K => solve_k::<K>(&robot, &target, json))
}

#[derive(Serialize)]
struct InvariantsJson {
    a: Vec<[f64; 3]>,
    phi: Vec<[[f64; 3]; 3]>,
}

#[derive(Serialize)]
struct FkJson {
    order: usize,
    target: Vec<Vec<HmdJson>>,
    pose: Vec<Vec<Vec<f64>>>,
    invariants: InvariantsJson,
}

fn matrix_text(m: &hmd_runtime::nalgebra::Matrix4<f64>, indent: &str) -> String {
    let mut s = String::new();
    for i in 0..4 {
        s.push_str(indent);
        s.push('[');
        for j in 0..4 {
            s.push_str(&format!(" {:>12.6}", m[(i, j)]));
        }
        s.push_str(" ]\n");
    }
    s
}

fn fk_k<const K: usize>(robot: &Robot, joints: &JointsFile, json: bool) -> CliResult {
    let chain = chain(robot)?;
    let q = joints.hmd::<K>()?;
    let state = chain.forward(&q);
    let t = state.tensor();
    let g = state.pose_derivatives();
    let inv = state.invariants();
    if json {
        let out = FkJson {
            order: K - 1,
            target: t
                .0
                .iter()
                .map(|row| row.iter().map(HmdJson::from_hmd).collect())
                .collect(),
            pose: g
                .iter()
                .map(|m| {
                    (0..4)
                        .map(|i| (0..4).map(|j| m[(i, j)]).collect())
                        .collect()
                })
                .collect(),
            invariants: InvariantsJson {
                a: inv.a.to_vec(),
                phi: inv.phi.to_vec(),
            },
        };
        print(&(serde_json::to_string_pretty(&out)? + "\n"))?;
        return Ok(0);
    }
    let mut s = format!(
        "robot {}, joints {} (order {})\n\n",
        robot.name,
        joints.file,
        K - 1
    );
    s.push_str("Joints (alpha + eps0 d, Taylor coefficients):\n");
    s.push_str(&fig2_form(&q));
    s.push_str("\nTarget HMD tensor R_hat (row major):\n");
    for i in 0..3 {
        for j in 0..3 {
            s.push_str(&format!("  R[{}][{}] = {}\n", i + 1, j + 1, t.0[i][j]));
        }
    }
    s.push_str("\nPose g and its time derivatives (4 x 4 homogeneous):\n");
    for (k, m) in g.iter().enumerate() {
        s.push_str(&format!("  {}:\n", crate::output::derivative_name("g", k)));
        s.push_str(&matrix_text(m, "    "));
    }
    if K > 1 {
        s.push_str(
            "\nInvariants (Eq. 2, 15, 16): the k-th order acceleration of the body point at r is\n\
             a_k + Phi_k r, with Phi_k = R^(k) R^T and a_k = rho^(k) - Phi_k rho.\n",
        );
    }
    for k in 1..K {
        s.push_str(&format!("  a_{k} = {}\n", vec3(inv.a[k])));
        s.push_str(&format!("  Phi_{k} = ["));
        for (i, row) in inv.phi[k].iter().enumerate() {
            if i > 0 {
                s.push_str("; ");
            }
            s.push_str(&format!("{:.9} {:.9} {:.9}", row[0], row[1], row[2]));
        }
        s.push_str("]\n");
    }
    print(&s)?;
    Ok(0)
}

/// `hmd fk`.
pub fn fk(robot: &Path, joints: &Path, json: bool) -> CliResult {
    let robot = Robot::from_file(robot)?;
    let joints = JointsFile::from_file(joints)?;
    with_k!(joints.order, K => fk_k::<K>(&robot, &joints, json))
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// `hmd check`.
pub fn check(robot_path: &Path) -> CliResult {
    let text = std::fs::read_to_string(robot_path)
        .map_err(|e| format!("{}: cannot read the file: {e}", robot_path.display()))?;
    let name = robot_path.display().to_string();
    let robot = Robot::parse_lines(&text, &name)?;
    let l = robot.lines;
    let mut s = format!("robot {} ({name})\n", robot.name);
    s.push_str("Joint lines (unit direction + eps0 moment), each valid:\n");
    for (i, line) in l.iter().enumerate() {
        s.push_str(&format!(
            "  u{} = {} + eps0 {}   closest point to the origin {}\n",
            i + 1,
            vec3(line.direction()),
            vec3(line.moment()),
            vec3(line.closest_point())
        ));
    }
    s.push_str("Consecutive axes (angle between directions, distance along the common normal):\n");
    for (a, b) in [(0usize, 1usize), (1, 2)] {
        let (ua, ub) = (l[a].direction(), l[b].direction());
        let c = cross(ua, ub);
        let sine = norm(c);
        let angle = sine.atan2(dot(ua, ub)).to_degrees();
        let dist = if sine > AXIS_PARALLEL_TOL {
            format!(
                "{:.9}",
                (dot(ua, l[b].moment()) + dot(ub, l[a].moment())).abs() / sine
            )
        } else {
            "(parallel)".to_string()
        };
        s.push_str(&format!(
            "  joints {} and {}: angle {angle:.6} deg, distance {dist}\n",
            a + 1,
            b + 1
        ));
    }
    s.push_str(&format!(
        "Main Theorem axis conditions (tolerance {AXIS_PARALLEL_TOL:e}):\n"
    ));
    let mut pass = true;
    for (a, b) in [(1usize, 0usize), (1, 2)] {
        let v = norm(cross(l[a].direction(), l[b].direction()));
        let ok = v > AXIS_PARALLEL_TOL;
        pass &= ok;
        s.push_str(&format!(
            "  |u{} x u{}| = {v:.9}  {}\n",
            a + 1,
            b + 1,
            if ok { "pass" } else { "FAIL (parallel axes)" }
        ));
    }
    let chain_result = Chain3C::new(l);
    if let Err(e) = &chain_result {
        pass = false;
        s.push_str(&format!("  {e}\n"));
    }
    s.push_str(if pass {
        "OK: the closed-form hyper-state IK applies to this robot.\n"
    } else {
        "FAIL: the closed-form IK does not apply to this robot.\n"
    });
    print(&s)?;
    if pass {
        Ok(0)
    } else {
        eprintln!("hmd: error: {name}: the Main Theorem's axis conditions fail");
        Ok(1)
    }
}
