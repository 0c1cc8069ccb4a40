//! `hmd solve`, `hmd fk`, `hmd check` for OPW arms (6R, spherical wrist).

use crate::branches::{print_solution, BranchOut, Layout};
use crate::output::{derivative_name, print, unit, vec3, CliResult};
use hmd::files::{JointLimits, JointsFile, OpwRobot, TargetFile};
use hmd_runtime::{Hmd, HyperState, OpwBranch};
use serde::Serialize;
use std::f64::consts::TAU;

/// The configuration of a branch slot (hmd-runtime's `OpwArm` table).
pub fn slot_name(slot: usize) -> String {
    format!(
        "shoulder {}, elbow {}, {}",
        if slot & 4 == 0 { "front" } else { "back" },
        if slot & 2 == 0 { "up" } else { "down" },
        if slot & 1 == 0 {
            "no wrist flip"
        } else {
            "wrist flip"
        }
    )
}

/// One joint limit exceeded by a branch.
#[derive(Serialize, Clone, Debug)]
pub struct Violation {
    /// Joint, 1-based.
    pub joint: usize,
    /// `position`, `velocity`, `acceleration` or `jerk`.
    pub quantity: &'static str,
    /// The joint's value (position) or derivative `k! c_k`.
    pub value: f64,
    /// Allowed interval.
    pub lower: f64,
    /// Allowed interval.
    pub upper: f64,
}

/// The limit check of one branch.
#[derive(Serialize, Clone, Debug)]
pub struct LimitReport {
    /// No limit given in the file is exceeded.
    pub within: bool,
    /// The limits exceeded.
    pub violations: Vec<Violation>,
    /// Limits given in the file but not checked: the target's order is too low.
    pub not_checked: Vec<&'static str>,
    /// Per joint, the number of turns `k` such that `joint + 2 pi k` is within the
    /// position limits (0 when no shift is needed or no position limits are given).
    pub position_turns: [i64; 6],
}

const QUANTITIES: [&str; 4] = ["position", "velocity", "acceleration", "jerk"];

/// Checks joint jets against limits: position modulo 2 pi (a joint with a range wider
/// than 2 pi may take the angle plus whole turns), derivative k (`k! c_k`) for k = 1..3.
pub fn check_limits<const K: usize>(
    joints: &[Hmd<f64, K>; 6],
    limits: &JointLimits,
) -> LimitReport {
    let mut r = LimitReport {
        within: true,
        violations: vec![],
        not_checked: vec![],
        position_turns: [0; 6],
    };
    if let Some(p) = &limits.position {
        for (i, (j, [lo, hi])) in joints.iter().zip(p).enumerate() {
            let x = j.re.c[0];
            let inside = |y: f64| y >= *lo && y <= *hi;
            if inside(x) {
                continue;
            }
            // The smallest shift x + 2 pi k >= lo.
            let k = ((lo - x) / TAU).ceil();
            if k.is_finite() && inside(x + TAU * k) {
                r.position_turns[i] = k as i64;
            } else {
                r.violations.push(Violation {
                    joint: i + 1,
                    quantity: "position",
                    value: x,
                    lower: *lo,
                    upper: *hi,
                });
            }
        }
    }
    for (k, q) in QUANTITIES.iter().enumerate().skip(1) {
        let Some(bound) = limits.derivative(k) else {
            continue;
        };
        if k >= K {
            r.not_checked.push(q);
            continue;
        }
        for (i, j) in joints.iter().enumerate() {
            let v = j.re.derivatives()[k];
            if v.is_nan() || v.abs() > bound[i] {
                r.violations.push(Violation {
                    joint: i + 1,
                    quantity: q,
                    value: v,
                    lower: -bound[i],
                    upper: bound[i],
                });
            }
        }
    }
    r.within = r.violations.is_empty();
    r
}

/// Table of angle derivatives (`theta^(k) = k! c_k`), one row per joint.
fn angle_table<const K: usize>(joints: &[Hmd<f64, K>; 6]) -> String {
    let w = 12;
    let mut s = format!("{:>7}", "joint");
    for k in 0..K {
        s.push_str(&format!(" {:>w$}", derivative_name("theta", k)));
    }
    s.push_str(&format!("\n{:>7}", ""));
    for k in 0..K {
        s.push_str(&format!(" {:>w$}", format!("[{}]", unit("rad", k))));
    }
    s.push('\n');
    for (i, j) in joints.iter().enumerate() {
        s.push_str(&format!("{:>7}", i + 1));
        for x in j.re.derivatives() {
            let mut v = format!("{x:.6}");
            if v == "-0.000000" {
                v = "0.000000".to_string();
            }
            s.push_str(&format!(" {v:>w$}"));
        }
        s.push('\n');
    }
    s
}

/// The text lines of a limit check (`hmd solve`).
pub fn limits_text(r: &LimitReport) -> String {
    let mut s = String::new();
    if r.within {
        s.push_str("  limits: within the robot file's limits");
        if !r.not_checked.is_empty() {
            s.push_str(&format!(
                " ({} not checked: the target's order is too low)",
                r.not_checked.join(", ")
            ));
        }
        s.push('\n');
    } else {
        s.push_str("  limits: EXCEEDED\n");
        for v in &r.violations {
            let name = derivative_name(
                "theta",
                QUANTITIES
                    .iter()
                    .position(|q| *q == v.quantity)
                    .unwrap_or(0),
            );
            s.push_str(&format!(
                "    joint {} {}: {name} = {:.6}, allowed [{}, {}]\n",
                v.joint, v.quantity, v.value, v.lower, v.upper
            ));
        }
        if !r.not_checked.is_empty() {
            s.push_str(&format!(
                "    not checked (the target's order is too low): {}\n",
                r.not_checked.join(", ")
            ));
        }
    }
    for (i, k) in r.position_turns.iter().enumerate() {
        if *k != 0 {
            s.push_str(&format!(
                "    joint {} is within its position limits as theta + {k} * 2 pi\n",
                i + 1
            ));
        }
    }
    s
}

fn branch_limits<const K: usize>(b: &OpwBranch<K>, robot: &OpwRobot) -> Option<LimitReport> {
    (b.status.is_valid() && !robot.limits.is_empty())
        .then(|| check_limits(&b.joints, &robot.limits))
}

/// `hmd solve` on an OPW arm.
pub fn solve_k<const K: usize>(robot: &OpwRobot, target: &TargetFile, json: bool) -> CliResult {
    let arm = robot.arm()?;
    let state: HyperState<K> = target.hyper_state::<K>()?;
    let solution = arm.inverse_tracked(&state);
    let scale = crate::output::tensor_scale(state.tensor());
    let branches: Vec<BranchOut<K>> = solution
        .branches
        .iter()
        .map(|b| BranchOut {
            joints: b.joints.to_vec(),
            status: b.status,
            status_error: b.check().err().map(|e| e.to_string()),
            valid: crate::output::accepted(b.status.is_valid(), b.fk_residual, scale),
            fk_residual: b.fk_residual,
            error_estimate: Some(b.error_estimate),
            limits: Some(branch_limits(b, robot)),
        })
        .collect();
    let heading = |slot: usize| format!("Branch {slot}: {}", slot_name(slot));
    let table = |j: &[Hmd<f64, K>]| match <&[Hmd<f64, K>; 6]>::try_from(j) {
        Ok(j) => angle_table(j),
        Err(_) => String::new(),
    };
    let layout = Layout {
        heading: &heading,
        configuration: Some(&slot_name),
        table: &table,
        robot: &robot.name,
        kind: " (OPW arm)",
        target: &target.file,
        footer:
            "Joint values in rad (sign corrections and offsets applied), derivatives k! c_k in \
                 rad/s^k.",
    };
    print_solution(&branches, scale, &layout, json)
}

/// Joints and the forward kinematics' hyper-state.
pub type JointsAndState<const K: usize> = (Vec<Hmd<f64, K>>, HyperState<K>);

/// The six joints of an OPW arm from a joints file (`hmd fk`), and their FK.
pub fn fk_state<const K: usize>(
    robot: &OpwRobot,
    joints: &JointsFile,
) -> Result<JointsAndState<K>, Box<dyn std::error::Error>> {
    let arm = robot.arm()?;
    let q = joints.revolute6::<K>()?;
    Ok((q.to_vec(), arm.forward(&q)))
}

/// `hmd check` on an OPW arm.
pub fn check(robot: &OpwRobot, name: &str) -> CliResult {
    let p = &robot.parameters;
    let mut s = format!(
        "robot {} ({}): OPW arm (6R, spherical wrist)\n",
        crate::escape(&robot.name),
        crate::escape(name)
    );
    s.push_str(&format!(
        "Lengths [m]: a1 = {}, a2 = {}, b = {}, c1 = {}, c2 = {}, c3 = {}, c4 = {}\n",
        p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4
    ));
    s.push_str(&format!("Offsets [rad]: {:?}\n", robot.offsets));
    s.push_str(&format!(
        "Sign corrections: {:?}  (model angle q = sign * joint - offset)\n",
        robot.sign_corrections
    ));
    let arm = match robot.arm() {
        Ok(a) => a,
        Err(e) => {
            s.push_str(&format!("FAIL: {e}\n"));
            print(&s)?;
            eprintln!("hmd: error: {}: {e}", crate::escape(name));
            return Ok(crate::output::EXIT_BAD_INPUT);
        }
    };
    s.push_str("Joint lines at model angles 0 (unit direction + eps0 moment):\n");
    for (i, l) in arm.joint_lines().iter().enumerate() {
        s.push_str(&format!(
            "  u{} = {} + eps0 {}\n",
            i + 1,
            vec3(l.direction()),
            vec3(l.moment())
        ));
    }
    let l = &robot.limits;
    if l.is_empty() {
        s.push_str("Limits: none given\n");
    } else {
        s.push_str("Limits (joint values, rad and s):\n");
        if let Some(pl) = &l.position {
            s.push_str(&format!("  position: {pl:?}\n"));
        }
        for (k, q) in QUANTITIES.iter().enumerate().skip(1) {
            if let Some(v) = l.derivative(k) {
                s.push_str(&format!("  {q}: {v:?}\n"));
            }
        }
    }
    s.push_str("OK: the closed-form OPW inverse (8 branches) applies to this robot.\n");
    print(&s)?;
    Ok(0)
}
