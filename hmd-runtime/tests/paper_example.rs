//! The paper's numerical example (Fig. 1 with the corrected moment of u2, ERRATA 1):
//! Algorithm 1 must reproduce every printed digit of Fig. 2 and Table 1.

mod common_paper;
use common_paper::paper;
use core::f64::consts::PI;
use hmd_runtime::{residual, Status};

/// Difference of two angles modulo 2 pi, in [-pi, pi].
fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b + PI).rem_euclid(2.0 * PI) - PI
}

#[test]
fn fig2_every_printed_digit() {
    let p = paper();
    let sol = p.chain.inverse(&p.target);
    for (b, branch) in sol.branches.iter().enumerate() {
        assert_eq!(
            branch.status,
            Status::VALID,
            "branch {b}: {}",
            branch.status
        );
        for j in 0..3 {
            let got = branch.joints[j];
            let want = p.fig2[b][j];
            for k in 0..4 {
                // Fig. 2 prints 9 decimals (ERRATA 2: the angle itself modulo 2 pi).
                let (g, w) = (got.re.c[k], want.re.c[k]);
                let e = if k == 0 { angle_diff(g, w) } else { g - w };
                assert!(
                    e.abs() < 1e-8 * w.abs().max(1.0),
                    "branch {b} joint {} re[{k}]: {g} vs {w}",
                    j + 1
                );
                let (g, w) = (got.du.c[k], want.du.c[k]);
                assert!(
                    (g - w).abs() < 1e-8 * w.abs().max(1.0),
                    "branch {b} joint {} du[{k}]: {g} vs {w}",
                    j + 1
                );
            }
        }
    }
}

#[test]
fn forward_kinematics_of_both_branches_meets_the_target() {
    let p = paper();
    let sol = p.chain.inverse(&p.target);
    for (b, branch) in sol.branches.iter().enumerate() {
        // Recomputed here, independently of the residual the solver reports.
        let fk = p.chain.forward_tensor(&branch.joints);
        let r = residual(&fk, p.target.tensor());
        assert!(r < 1e-12, "branch {b}: residual {r:e}");
        assert!((branch.fk_residual - r).abs() <= 1e-15);
    }
}

/// Table 1 as printed (time derivatives), with the three entries lost in print restored
/// from Fig. 2 (ERRATA 3: alpha''' = -18, d = -1, d' = -12 for solution 1, joint 1).
/// Rows: alpha, alpha', alpha'', alpha''', d, d', d'', d'''. The table truncates to 4
/// decimals, so compare within 1e-4 (3.1415 is the printed, truncated pi).
#[allow(clippy::approx_constant)]
const TABLE1: [[[f64; 8]; 3]; 2] = [
    [
        [3.1415, 6.0, -2.0, -18.0, -1.0, -12.0, 9.6568, 324.0],
        [
            -1.9106, 0.0, 0.0, 25.4558, -3.1380, 8.4852, 48.0832, -318.1980,
        ],
        [
            1.9106, 0.0, -2.8284, 0.0, -5.1045, -8.4852, 54.9116, 195.1614,
        ],
    ],
    [
        [0.0, 6.0, -2.0, 18.0, 1.0, 0.0, 77.6568, -36.0],
        [0.0, 0.0, 0.0, -25.4558, 0.0, -8.4852, -48.0832, 318.1980],
        [0.0, 0.0, -2.8284, 0.0, 0.0, -8.4852, 54.9116, 246.0731],
    ],
];

#[test]
fn table1_time_derivatives() {
    let p = paper();
    let sol = p.chain.inverse(&p.target);
    for (b, branch) in sol.branches.iter().enumerate() {
        for (j, joint) in branch.joints.iter().enumerate() {
            let (alpha, d) = joint.derivatives();
            let got: Vec<f64> = alpha.iter().chain(d.iter()).copied().collect();
            for (q, (&g, &w)) in got.iter().zip(TABLE1[b][j].iter()).enumerate() {
                let e = if q == 0 { angle_diff(g, w) } else { g - w };
                assert!(
                    e.abs() < 1e-4,
                    "solution {} joint {} quantity {q}: {g} vs printed {w}",
                    b + 1,
                    j + 1
                );
            }
        }
    }
}

#[test]
fn printed_moment_of_u2_is_wrong() {
    // ERRATA 1: with the moment as printed, u2 is not a unit line.
    let s = core::f64::consts::FRAC_1_SQRT_2;
    let err = hmd_runtime::Line::new([s, 0.0, s], [0.353553391, 0.0, 0.353553391]).unwrap_err();
    match err {
        hmd_runtime::LineError::NotOrthogonal { dot, .. } => assert!((dot - 0.5).abs() < 1e-8),
        e => panic!("unexpected error {e}"),
    }
}

#[test]
fn huge_coefficients_do_not_defeat_the_orthogonality_check() {
    // A scaled identity is not orthogonal at any scale, including where scale^2 overflows.
    for s in [2.0, 1e100, 1e160, 1e300] {
        let mut t = hmd_runtime::DualTensor::<f64, 2>::identity();
        for i in 0..3 {
            t.0[i][i].re.c[0] = s;
        }
        let r = hmd_runtime::HyperState::from_tensor(t);
        assert!(
            matches!(r, Err(hmd_runtime::TargetError::NotOrthogonal { .. })),
            "scale {s}: {r:?}"
        );
    }
}
