//! The branch printer of `hmd solve`, text and JSON, for any joint count: 3C chains (two
//! branches of three cylindrical joints) and OPW arms (eight slots of six revolute joints).

use crate::kin::residual_rejection;
use crate::kin_opw::{limits_text, LimitReport};
use crate::output::{print, CliResult, EXIT_NO_VALID_BRANCH, EXIT_OK};
use hmd::files::HmdJson;
use hmd_runtime::{Hmd, Status};
use serde::Serialize;

/// One branch of a solution, as printed.
pub struct BranchOut<const K: usize> {
    /// The joints, base to tip.
    pub joints: Vec<Hmd<f64, K>>,
    /// The status bits.
    pub status: Status,
    /// Why the status bits say not valid, worded for the robot kind (`None`: all set).
    pub status_error: Option<String>,
    /// Reported valid: every status bit and the forward-kinematics residual gate.
    pub valid: bool,
    /// Forward-kinematics residual.
    pub fk_residual: f64,
    /// `Some` for robot kinds with an error estimate (3C chains, OPW arms): the estimate.
    pub error_estimate: Option<f64>,
    /// `Some` for robot kinds with joint limits (OPW arms): the check, `None` for an
    /// invalid branch or a robot file without limits.
    pub limits: Option<Option<LimitReport>>,
}

/// How a robot kind names and tabulates its branches.
pub struct Layout<'a, const K: usize> {
    /// The text heading of the branch in a slot.
    pub heading: &'a dyn Fn(usize) -> String,
    /// The JSON `configuration` of a slot (`Some` adds `slot` and `configuration`).
    pub configuration: Option<&'a dyn Fn(usize) -> String>,
    /// The text table of a branch's joints.
    pub table: &'a dyn Fn(&[Hmd<f64, K>]) -> String,
    /// The robot's name (escaped when printed).
    pub robot: &'a str,
    /// What follows the name in the first line: `""` or `" (OPW arm)"`.
    pub kind: &'a str,
    /// The target file's name (escaped when printed).
    pub target: &'a str,
    /// The last line of the text output (units).
    pub footer: &'a str,
}

#[derive(Serialize)]
struct BranchJson {
    #[serde(skip_serializing_if = "Option::is_none")]
    slot: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    configuration: Option<String>,
    status: u32,
    valid: bool,
    fk_residual: f64,
    /// Estimated relative error of the least accurate coefficient (null when not finite).
    #[serde(skip_serializing_if = "Option::is_none")]
    error_estimate: Option<Option<f64>>,
    joints: Vec<HmdJson>,
    /// `null` for an invalid branch or a robot without limits.
    #[serde(skip_serializing_if = "Option::is_none")]
    limits: Option<Option<LimitReport>>,
}

#[derive(Serialize)]
struct SolveJson {
    order: usize,
    branches: Vec<BranchJson>,
}

/// Prints a solution (text or JSON) and returns `hmd solve`'s exit status: 0 if some
/// branch is valid, [`EXIT_NO_VALID_BRANCH`] if none is.
pub fn print_solution<const K: usize>(
    branches: &[BranchOut<K>],
    scale: f64,
    layout: &Layout<K>,
    json: bool,
) -> CliResult {
    let any_valid = branches.iter().any(|b| b.valid);
    let code = if any_valid {
        EXIT_OK
    } else {
        EXIT_NO_VALID_BRANCH
    };
    if json {
        let out = SolveJson {
            order: K - 1,
            branches: branches
                .iter()
                .enumerate()
                .map(|(slot, b)| BranchJson {
                    slot: layout.configuration.map(|_| slot),
                    configuration: layout.configuration.map(|c| c(slot)),
                    status: b.status.0,
                    valid: b.valid,
                    fk_residual: b.fk_residual,
                    error_estimate: b.error_estimate.map(|e| e.is_finite().then_some(e)),
                    joints: b.joints.iter().map(HmdJson::from_hmd).collect(),
                    limits: b.limits.clone(),
                })
                .collect(),
        };
        print(&(serde_json::to_string_pretty(&out)? + "\n"))?;
        return Ok(code);
    }
    let mut s = format!(
        "robot {}{}, target {} (order {})\n\n",
        crate::escape(layout.robot),
        layout.kind,
        crate::escape(layout.target),
        K - 1
    );
    for (slot, b) in branches.iter().enumerate() {
        s.push_str(&format!("{}\n", (layout.heading)(slot)));
        s.push_str(&format!(
            "  status: {}{}\n",
            b.status,
            match &b.status_error {
                None if b.valid => ", valid".to_string(),
                None => residual_rejection(b.fk_residual, scale),
                Some(e) => format!(", NOT valid: {e}"),
            }
        ));
        s.push_str(&format!(
            "  forward-kinematics residual: {:.3e}\n",
            b.fk_residual
        ));
        if let Some(e) = b.error_estimate {
            s.push_str(&format!(
                "  estimated relative error (least accurate coefficient): {e:.3e}\n"
            ));
        }
        s.push_str(&(layout.table)(&b.joints));
        if let Some(Some(r)) = &b.limits {
            s.push_str(&limits_text(r));
        }
        s.push('\n');
    }
    s.push_str(layout.footer);
    s.push('\n');
    print(&s)?;
    if !any_valid {
        eprintln!("hmd: no valid branch for this target (see the status lines)");
    }
    Ok(code)
}
