//! `hmd solve`, `hmd fk`, `hmd check` (3C chains here, OPW arms in `kin_opw`).

use crate::branches::{print_solution, BranchOut, Layout};
use crate::kin_opw;
use crate::output::{
    accepted, derivative_table, fig2_form, print, tensor_scale, vec3, with_k, CliResult,
    FK_RESIDUAL_GATE,
};
use hmd::files::{HmdJson, JointsFile, Robot, RobotFile, TargetFile};
use hmd_runtime::{Chain3C, Hmd, HyperState, AXIS_PARALLEL_TOL};
use serde::Serialize;
use std::path::Path;

fn chain(robot: &Robot) -> Result<Chain3C<f64>, Box<dyn std::error::Error>> {
    Ok(robot.chain()?)
}

fn solve_k<const K: usize>(robot: &Robot, target: &TargetFile, json: bool) -> CliResult {
    let chain = chain(robot)?;
    let state: HyperState<K> = target.hyper_state::<K>()?;
    let solution = chain.inverse_tracked(&state);
    let scale = tensor_scale(state.tensor());
    let branches: Vec<BranchOut<K>> = solution
        .branches
        .iter()
        .map(|b| BranchOut {
            joints: b.joints.to_vec(),
            status: b.status,
            status_error: b.status.check().err().map(|e| e.to_string()),
            valid: accepted(b.status.is_valid(), b.fk_residual, scale),
            fk_residual: b.fk_residual,
            error_estimate: Some(b.error_estimate),
            limits: None,
        })
        .collect();
    let heading = |b: usize| {
        format!(
            "Branch {b}{}",
            if b == 0 { " (primary solution)" } else { "" }
        )
    };
    let table = |j: &[Hmd<f64, K>]| match <&[Hmd<f64, K>; 3]>::try_from(j) {
        Ok(j) => fig2_form(j) + &derivative_table(j, &|_, _, _| false),
        Err(_) => String::new(),
    };
    let layout = Layout {
        heading: &heading,
        configuration: None,
        table: &table,
        robot: &robot.name,
        kind: "",
        target: &target.file,
        footer: "Angles in rad, translations in the robot file's length unit, time in s.",
    };
    print_solution(&branches, scale, &layout, json)
}

/// The status line's words for a branch whose status bits are set but whose
/// forward-kinematics residual exceeds the gate.
pub fn residual_rejection(fk_residual: f64, scale: f64) -> String {
    format!(
        ", NOT valid: the forward-kinematics residual {fk_residual:.3e} exceeds \
         {FK_RESIDUAL_GATE:e} max(1, largest target coefficient {})",
        hmd::files::short_number(scale)
    )
}

/// `hmd solve`.
pub fn solve(robot: &Path, target: &Path, json: bool) -> CliResult {
    let robot = RobotFile::from_file(robot)?;
    let target = TargetFile::from_file(target)?;
    match &robot {
        RobotFile::Chain3C(r) => with_k!(target.order, K => solve_k::<K>(r, &target, json)),
        RobotFile::Opw(r) => with_k!(target.order, K => kin_opw::solve_k::<K>(r, &target, json)),
    }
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

fn fk_k<const K: usize>(robot: &RobotFile, joints: &JointsFile, json: bool) -> CliResult {
    let (q, state): (Vec<Hmd<f64, K>>, HyperState<K>) = match robot {
        RobotFile::Chain3C(r) => {
            let q = joints.hmd::<K>()?;
            (q.to_vec(), chain(r)?.forward(&q))
        }
        RobotFile::Opw(r) => kin_opw::fk_state::<K>(r, joints)?,
    };
    let t = state.tensor();
    let g = state.pose_derivatives();
    let inv = state.invariants();
    if let Some((entry, x)) = first_non_finite(t, &g, &inv.a, &inv.phi) {
        return Err(format!(
            "{}: the forward kinematics is not finite: {entry} is {x} (the joints' \
             coefficients are too large for f64 arithmetic); nothing printed",
            crate::escape(&joints.file)
        )
        .into());
    }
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
        crate::escape(robot.name()),
        crate::escape(&joints.file),
        K - 1
    );
    s.push_str("Joints (alpha + eps0 d, Taylor coefficients):\n");
    for (i, j) in q.iter().enumerate() {
        s.push_str(&format!("  alpha{}_hat = {}\n", i + 1, j));
    }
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

/// The first number of `hmd fk`'s output that is not finite, named as in `--json`
/// (0-based: `target[0][1].du[3]`, `pose[2][0][3]`, `invariants.phi[1][2][0]`), with it.
/// JSON has no infinity or NaN (serde_json writes null): such a result is an error,
/// never a silent null.
fn first_non_finite<const K: usize>(
    t: &hmd_runtime::DualTensor<f64, K>,
    g: &[hmd_runtime::nalgebra::Matrix4<f64>],
    a: &[[f64; 3]],
    phi: &[[[f64; 3]; 3]],
) -> Option<(String, f64)> {
    for (i, row) in t.0.iter().enumerate() {
        for (j, h) in row.iter().enumerate() {
            for (part, c) in [("re", &h.re.c), ("du", &h.du.c)] {
                if let Some(k) = c.iter().position(|x| !x.is_finite()) {
                    return Some((format!("target[{i}][{j}].{part}[{k}]"), c[k]));
                }
            }
        }
    }
    for (k, m) in g.iter().enumerate() {
        for i in 0..4 {
            for j in 0..4 {
                if !m[(i, j)].is_finite() {
                    return Some((format!("pose[{k}][{i}][{j}]"), m[(i, j)]));
                }
            }
        }
    }
    for (k, v) in a.iter().enumerate() {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Some((format!("invariants.a[{k}][{i}]"), v[i]));
        }
    }
    for (k, m) in phi.iter().enumerate() {
        for (i, row) in m.iter().enumerate() {
            if let Some(j) = row.iter().position(|x| !x.is_finite()) {
                return Some((format!("invariants.phi[{k}][{i}][{j}]"), row[j]));
            }
        }
    }
    None
}

/// `hmd fk`.
pub fn fk(robot: &Path, joints: &Path, json: bool) -> CliResult {
    let robot = RobotFile::from_file(robot)?;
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
    let text = hmd::files::read_file(robot_path)?;
    let name = robot_path.display().to_string();
    if RobotFile::is_opw_toml(&text, &name)? {
        let robot = hmd::files::OpwRobot::from_toml_str(&text, &name)?;
        return kin_opw::check(&robot, &name);
    }
    let robot = Robot::parse_lines(&text, &name)?;
    let l = robot.lines;
    let mut s = format!(
        "robot {} ({})\n",
        crate::escape(&robot.name),
        crate::escape(&name)
    );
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
        match &chain_result {
            // The loader's error: the file, the line and column of the joint named (its
            // direction), and the message, as solve, fk and the others report it.
            Err(e) => match Robot::from_toml_str(&text, &name) {
                Err(file_error) => eprintln!("hmd: error: {file_error}"),
                Ok(_) => eprintln!("hmd: error: {}: {e}", crate::escape(&name)),
            },
            Ok(_) => eprintln!(
                "hmd: error: {}: the Main Theorem's axis conditions fail",
                crate::escape(&name)
            ),
        }
        Ok(crate::output::EXIT_BAD_INPUT)
    }
}
