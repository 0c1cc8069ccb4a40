//! `hmd demo`: the paper's numerical example (Section 5, Fig. 1, Fig. 2, Table 1).

use crate::output::{angle_distance, derivative_table, fig2_form, print, vec3, CliResult};
use hmd::files::HmdJson;
use hmd_runtime::{residual, Chain3C, DualTensor, Hmd, HyperState, Line};
use serde::Deserialize;

/// The corrected Fig. 1 input and the printed Fig. 2 output (a copy of
/// `shared/vectors/paper_example.json`, kept in the repository).
const PAPER_EXAMPLE: &str = include_str!("../examples/paper_example.json");

#[derive(Deserialize)]
struct Axis {
    direction: [f64; 3],
    moment: [f64; 3],
}

#[derive(Deserialize)]
struct Example {
    order: usize,
    axes: Vec<Axis>,
    target_row_major: Vec<Vec<HmdJson>>,
    solutions_as_printed_in_fig2: Vec<Vec<HmdJson>>,
}

const K: usize = 4;

fn hmd(h: &HmdJson) -> Result<Hmd<f64, K>, String> {
    h.to_hmd::<K>()
        .ok_or_else(|| "embedded example: an HMD number is not of order 3".to_string())
}

/// Largest difference to the printed Fig. 2 (the eps^0 angle compared modulo 2 pi).
fn fig2_difference(joints: &[Hmd<f64, K>; 3], printed: &[Hmd<f64, K>; 3]) -> f64 {
    let mut worst = 0.0f64;
    for (j, p) in joints.iter().zip(printed) {
        for k in 0..K {
            let re = if k == 0 {
                angle_distance(j.re.c[0], p.re.c[0])
            } else {
                (j.re.c[k] - p.re.c[k]).abs()
            };
            worst = worst.max(re).max((j.du.c[k] - p.du.c[k]).abs());
        }
    }
    if worst.is_nan() {
        f64::INFINITY
    } else {
        worst
    }
}

/// Runs the demo.
pub fn run() -> CliResult {
    let ex: Example =
        serde_json::from_str(PAPER_EXAMPLE).map_err(|e| format!("embedded paper example: {e}"))?;
    if ex.order != 3 || ex.axes.len() != 3 || ex.target_row_major.len() != 3 {
        return Err("embedded paper example has an unexpected shape".into());
    }
    let mut lines = [Line::new_unchecked([0.0; 3], [0.0; 3]); 3];
    for (l, a) in lines.iter_mut().zip(&ex.axes) {
        *l = Line::new(a.direction, a.moment)?;
    }
    let chain = Chain3C::new(lines)?;
    let mut tensor = DualTensor::<f64, K>::zero();
    for (i, row) in ex.target_row_major.iter().enumerate() {
        for (j, h) in row.iter().enumerate().take(3) {
            tensor.0[i][j] = hmd(h)?;
        }
    }
    let target = HyperState::from_tensor(tensor)?;
    let mut printed = [[Hmd::<f64, K>::zero(); 3]; 2];
    for (b, sol) in ex.solutions_as_printed_in_fig2.iter().enumerate().take(2) {
        for (j, h) in sol.iter().enumerate().take(3) {
            printed[b][j] = hmd(h)?;
        }
    }

    let mut s = String::new();
    s.push_str(
        "hmd demo: the paper's numerical example (Section 5): Algorithm 1, the closed-form\n\
         inverse kinematics of a 3C chain on the hyper-state of order 3 (pose, velocity,\n\
         acceleration, jerk). HMD numbers x = sum_k (re_k + eps0 du_k) eps^k, Taylor coefficients.\n\n",
    );
    s.push_str("-----INPUT DATA----- (Fig. 1, u2's moment corrected: see ERRATA 1 below)\n");
    for (i, l) in lines.iter().enumerate() {
        s.push_str(&format!(
            "  u{} = {} + eps0 {}\n",
            i + 1,
            vec3(l.direction()),
            vec3(l.moment())
        ));
    }
    s.push_str("  R_target_hat (row major):\n");
    for i in 0..3 {
        for j in 0..3 {
            s.push_str(&format!(
                "    R[{}][{}] = {}\n",
                i + 1,
                j + 1,
                tensor.0[i][j]
            ));
        }
    }
    s.push_str(
        "  The target is a proper orthogonal HMD tensor (R R^T = I to every coefficient), and the\n  \
         axes satisfy the Main Theorem's conditions u2 x u1 != 0, u2 x u3 != 0.\n\n",
    );

    let solution = chain.inverse(&target);
    let names = ["PRIMARY", "SECONDARY"];
    for (b, branch) in solution.branches.iter().enumerate() {
        s.push_str(&format!(
            "-----{} SOLUTION----- (branch {b}, Fig. 2)\n",
            names[b]
        ));
        s.push_str(&fig2_form(&branch.joints));
        s.push_str(&format!(
            "  status: {}{}\n",
            branch.status,
            if branch.status.is_valid() {
                ", valid"
            } else {
                ", NOT valid"
            }
        ));
        s.push_str(&format!(
            "  forward-kinematics residual: {:.3e} (largest coefficient of FK(joints) - target)\n",
            branch.fk_residual
        ));
        s.push_str(&format!(
            "  largest difference to the printed Fig. 2: {:.3e} (angles compared modulo 2 pi)\n\n",
            fig2_difference(&branch.joints, &printed[b])
        ));
    }
    if solution.branches[0].joints[0].re.c[0] < 0.0 {
        s.push_str(
            "  (ERRATA 2: alpha1 of the primary solution is -pi here, +pi in Fig. 2: the same angle.)\n\n",
        );
    }

    s.push_str("Table 1. Kinematic quantities extracted (time derivatives: k! times the eps^k coefficient)\n");
    for (b, branch) in solution.branches.iter().enumerate() {
        s.push_str(&format!("Solution {}\n", b + 1));
        // ERRATA 3: Solution 1, joint 1: alpha''', d, d' are lost in the paper's print.
        let lost = move |joint: usize, is_d: bool, k: usize| {
            b == 0 && joint == 0 && ((!is_d && k == 3) || (is_d && k <= 1))
        };
        s.push_str(&derivative_table(&branch.joints, &lost));
    }
    let (a1, d1) = solution.branches[0].joints[0].derivatives();
    s.push_str(&format!(
        "  * lost in the paper's Table 1 (ERRATA 3), recovered here: alpha1''' = {:.4}, d1 = {:.4}, \
         d1' = {:.4}\n\n",
        a1[3], d1[0], d1[1]
    ));

    // ERRATA 1: what the printed moment of u2 does.
    let printed_u2 = ex.axes[1].direction;
    let printed_m2 = {
        let m = ex.axes[1].moment;
        [m[0], m[1], -m[2]]
    };
    s.push_str("Erratum corrected (ERRATA 1, the sign of u2's moment):\n");
    s.push_str(&format!(
        "  Fig. 1 prints u2 = {} + eps0 {}.\n",
        vec3(printed_u2),
        vec3(printed_m2)
    ));
    match Line::new(printed_u2, printed_m2) {
        Err(e) => s.push_str(&format!("  hmd rejects that line: {e}.\n")),
        Ok(_) => s.push_str("  (the printed line is accepted: unexpected)\n"),
    }
    let bad = Chain3C::new_unchecked([
        lines[0],
        Line::new_unchecked(printed_u2, printed_m2),
        lines[2],
    ]);
    let raw = bad.inverse_raw(target.tensor());
    let r = residual(&bad.forward_tensor(&raw.joints[0]), target.tensor());
    s.push_str(&format!(
        "  Run anyway, Algorithm 1's primary solution misses the target by {r:.3} in forward kinematics.\n  \
         With the moment {} (used above) every printed digit of Fig. 2 is reproduced.\n",
        vec3(lines[1].moment())
    ));
    print(&s)?;
    let ok = solution.branches.iter().all(|b| b.status.is_valid());
    Ok(if ok { 0 } else { 2 })
}
