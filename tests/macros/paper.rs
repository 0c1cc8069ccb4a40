//! The paper's arm through `#[chain3c]` reproduces Fig. 2 (examples/paper_example.json).

use hmd_runtime::{DualTensor, Hmd, Status};
use hmd_test_kit::paper::{self, Coefficients};

/// Fig. 1's arm as the issue writes it (joint 3 located by a point; its moment
/// `p x u` is the JSON's `[1, -1, 0]`).
#[hmd_macros::chain3c(
    order = 3,
    joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
    joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.35355339059327373, 0.0, -0.35355339059327373]),
    joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], point = [0.0, 0.0, 1.4142135623730951]),
)]
pub struct PaperArm;

fn hmd4(c: &Coefficients) -> Hmd<f64, 4> {
    Hmd::from_coefficients(c.re, c.du)
}

fn target() -> DualTensor<f64, 4> {
    DualTensor(paper::example().target.map(|row| row.map(|c| hmd4(&c))))
}

/// `a` and `b` agree to 1e-8 relative (Fig. 2 prints ~9 digits); `re[0]` modulo 2 pi.
fn assert_close(a: &Hmd<f64, 4>, b: &Hmd<f64, 4>, what: &str) {
    let tau = core::f64::consts::TAU;
    for k in 0..4 {
        for (x, y, part) in [(a.re.c[k], b.re.c[k], "re"), (a.du.c[k], b.du.c[k], "du")] {
            let mut e = x - y;
            if part == "re" && k == 0 {
                e -= (e / tau).round() * tau;
            }
            assert!(
                e.abs() <= 1e-8 * y.abs().max(1.0),
                "{what} {part}[{k}]: macro {x}, Fig. 2 {y}"
            );
        }
    }
}

#[test]
fn macro_axes_are_the_papers() {
    let p = paper::example();
    for (i, row) in PaperArm::AXES.iter().enumerate() {
        for c in 0..3 {
            let (d, m) = (p.directions[i][c], p.moments[i][c]);
            assert!((row[c] - d).abs() < 1e-12, "joint {} direction", i + 1);
            assert!((row[3 + c] - m).abs() < 1e-12, "joint {} moment", i + 1);
        }
    }
    assert_eq!(PaperArm::ORDER, 3);
    assert_eq!(PaperArm::TARGET_LEN, 72);
}

#[test]
fn chain3c_reproduces_fig2() {
    let fig2 = paper::example().fig2;
    let solution = PaperArm::ik(&target());
    for (b, branch) in solution.branches.iter().enumerate() {
        assert_eq!(branch.status, Status::VALID, "branch {b}");
        assert!(
            branch.fk_residual < 1e-12,
            "branch {b}: {}",
            branch.fk_residual
        );
        for (j, want) in fig2[b].iter().enumerate() {
            let want = hmd4(want);
            assert_close(
                &branch.joints[j],
                &want,
                &format!("branch {b} joint {}", j + 1),
            );
        }
    }
}

#[test]
fn flat_kernel_reproduces_fig2() {
    let fig2 = paper::example().fig2;
    let mut flat = [0.0; 72];
    for (e, x) in target().0.iter().flatten().enumerate() {
        flat[8 * e..8 * e + 4].copy_from_slice(&x.re.c);
        flat[8 * e + 4..8 * e + 8].copy_from_slice(&x.du.c);
    }
    let mut joints = [0.0; 48];
    let mut status = [0u32; 2];
    PaperArm::ik_flat(&flat, &mut joints, &mut status);
    assert_eq!(status, [Status::VALID.0; 2]);
    for (b, printed) in fig2.iter().enumerate() {
        for (j, want) in printed.iter().enumerate() {
            let o = (3 * b + j) * 8;
            let got = Hmd::from_coefficients(
                core::array::from_fn(|k| joints[o + k]),
                core::array::from_fn(|k| joints[o + 4 + k]),
            );
            assert_close(
                &got,
                &hmd4(want),
                &format!("flat branch {b} joint {}", j + 1),
            );
        }
    }
}

#[test]
fn the_macro_reports_the_runtimes_error_estimate() {
    let p = paper::example();
    let chain = hmd_runtime::Chain3C::new(core::array::from_fn(|i| {
        hmd_runtime::Line::new(p.directions[i], p.moments[i]).unwrap()
    }))
    .unwrap();
    let state = hmd_runtime::HyperState::from_tensor(target()).unwrap();
    let runtime = chain.inverse(&state);
    let generated = PaperArm::ik(&target());
    for b in 0..2 {
        let (g, r) = (
            generated.branches[b].error_estimate,
            runtime.branches[b].error_estimate,
        );
        assert!(
            g.is_finite() && g <= hmd_runtime::VALID_TOL,
            "branch {b}: {g:e}"
        );
        assert!(
            (g - r).abs() <= 1e-12 * r.abs(),
            "branch {b}: {g:e} vs {r:e}"
        );
    }
}
