//! Bad input: each gets its exact error (safe API) or status flag (raw kernel), never a
//! panic.

mod common;

use common::{cross, dot, paper_chain};
use hmd_runtime::nalgebra::{Isometry3, Matrix4, Vector3};
use hmd_runtime::{
    Chain3C, ChainError, DualTensor, Hmd, HyperState, IkError, Line, LineError, Status, TargetError,
};

/// u1 = x, u2 at 30 degrees from x in the xy plane, u3 = x: reachable targets have
/// `x . R x` in [cos 60deg, 1] (Eq. 21).
fn thirty_degree_chain() -> Chain3C<f64> {
    let (s, c) = 30f64.to_radians().sin_cos();
    Chain3C::new([
        Line::through_point([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]).unwrap(),
        Line::through_point([c, s, 0.0], [0.0, 0.0, 1.0]).unwrap(),
        Line::through_point([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]).unwrap(),
    ])
    .unwrap()
}

#[test]
fn line_errors() {
    assert_eq!(
        Line::new([0.0; 3], [0.0, 0.0, 1.0]),
        Err(LineError::ZeroDirection { length: 0.0 })
    );
    // A direction that is not unit is normalized, the moment divided by the same length.
    let e = Line::new([2.0, 0.0, 0.0], [1.0, 2.0, 0.0]).unwrap_err();
    let tol = 1e-9 * (0.25f64 + 1.0).sqrt();
    assert_eq!(
        e,
        LineError::NotOrthogonal {
            dot: 0.5,
            tolerance: tol
        }
    );
    assert!(e.to_string().contains("direction . moment = 0.5"), "{e}");
    assert_eq!(
        Line::new([f64::NAN, 0.0, 1.0], [0.0; 3]),
        Err(LineError::NotFinite {
            quantity: "direction"
        })
    );
    assert_eq!(
        Line::new([1.0, 0.0, 0.0], [0.0, f64::INFINITY, 0.0]),
        Err(LineError::NotFinite { quantity: "moment" })
    );
    assert_eq!(
        Line::through_point([1.0, 0.0, 0.0], [0.0, f64::NAN, 0.0]),
        Err(LineError::NotFinite { quantity: "point" })
    );
    assert_eq!(
        Line::through_point([0.0; 3], [1.0, 2.0, 3.0]),
        Err(LineError::ZeroDirection { length: 0.0 })
    );
    // Huge but finite coordinates are normalized without overflow (|d| = inf in f64).
    let l = Line::new([1e200, 1e200, 0.0], [0.0, 0.0, 3e200]).unwrap();
    let h = core::f64::consts::FRAC_1_SQRT_2;
    assert!((l.direction()[0] - h).abs() < 1e-15 && (l.direction()[1] - h).abs() < 1e-15);
    assert!((l.moment()[2] - 3.0 * h).abs() < 1e-14);
    // The checks pass on good data: a line through a point has its moment p x u.
    let l = Line::through_point([0.0, 0.0, 2.0], [1.0, 2.0, 3.0]).unwrap();
    assert_eq!(l.direction(), [0.0, 0.0, 1.0]);
    assert_eq!(l.moment(), cross([1.0, 2.0, 3.0], [0.0, 0.0, 1.0]));
}

#[test]
fn chain_errors() {
    let x = |p: [f64; 3]| Line::through_point([1.0, 0.0, 0.0], p).unwrap();
    let y = Line::through_point([0.0, 1.0, 0.0], [0.0; 3]).unwrap();
    let e = Chain3C::new([x([0.0; 3]), x([0.0, 1.0, 0.0]), y]).unwrap_err();
    assert_eq!(
        e,
        ChainError::ParallelAxes {
            first: 1,
            second: 2,
            sine: 0.0
        }
    );
    assert!(
        e.to_string().contains("joint 2 is parallel to joint 1"),
        "{e}"
    );
    // Anti-parallel joints 2 and 3.
    let minus_y = Line::through_point([0.0, -1.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
    assert_eq!(
        Chain3C::new([x([0.0; 3]), y, minus_y]),
        Err(ChainError::ParallelAxes {
            first: 2,
            second: 3,
            sine: 0.0
        })
    );
    // Nearly parallel: the sine is reported.
    let tilted = Line::new([1.0, 1e-10, 0.0], [0.0; 3]).unwrap();
    match Chain3C::new([x([0.0; 3]), tilted, y]) {
        Err(ChainError::ParallelAxes {
            first: 1,
            second: 2,
            sine,
        }) => assert!((sine - 1e-10).abs() < 1e-20, "{sine}"),
        other => panic!("{other:?}"),
    }
    // Joints 1 and 3 may be parallel (only consecutive axes matter).
    assert!(Chain3C::new([x([0.0; 3]), y, x([0.0, 0.0, 1.0])]).is_ok());
    // An unchecked line that is not unit.
    let bad = Line::new_unchecked([2.0, 0.0, 0.0], [0.0; 3]);
    assert_eq!(
        Chain3C::new([y, bad, x([0.0; 3])]),
        Err(ChainError::NotUnitLine {
            joint: 2,
            error: 1.0
        })
    );
    let nan = Line::new_unchecked([f64::NAN, 0.0, 0.0], [0.0; 3]);
    assert!(matches!(
        Chain3C::new([nan, y, x([0.0; 3])]),
        Err(ChainError::NotUnitLine { joint: 1, .. })
    ));
    // Unchecked lines that fail the axis conditions: the inverse reports no valid branch
    // (the flags are in the status, for runtime-axes kernels), whatever the target.
    let joints = [
        Hmd::<f64, 2>::from_coefficients([0.3, 0.2], [0.1, 0.0]),
        Hmd::from_coefficients([-0.7, 0.1], [0.2, 0.3]),
        Hmd::from_coefficients([1.1, -0.4], [-0.1, 0.0]),
    ];
    let good = [
        y,
        x([0.0; 3]),
        Line::new([0.0, 0.0, 1.0], [0.5, 0.0, 0.0]).unwrap(),
    ];
    let valid = |lines: [Line<f64>; 3]| {
        let chain = Chain3C::new_unchecked(lines);
        let raw = chain.inverse_raw(&chain.forward_tensor(&joints));
        raw.status_bits().map(|s| Status(s).is_valid())
    };
    assert!(
        valid(good).contains(&true),
        "the valid chain has a valid branch"
    );
    let twice = Line::new_unchecked([0.0, 2.0, 0.0], [0.0; 3]);
    let near_parallel = Line::new([1.0, 1e-10, 0.0], [0.0; 3]).unwrap();
    for bad in [[twice, good[1], good[2]], [good[0], good[1], near_parallel]] {
        assert_eq!(valid(bad), [false, false], "{bad:?}");
    }
    // A NaN or infinite moment of a unit direction: `u . m` is NaN, which `max` would
    // drop; the measure is infinite and fails in the constructor and in the flags.
    for bad_moment in [f64::NAN, f64::INFINITY] {
        let line = Line::new_unchecked([0.0, 0.0, 1.0], [0.0, bad_moment, 0.0]);
        assert!(
            matches!(
                Chain3C::new([y, x([0.0; 3]), line]),
                Err(ChainError::NotUnitLine { joint: 3, error }) if error == f64::INFINITY
            ),
            "moment {bad_moment}"
        );
        let mut flat = [0.0; 18];
        for (i, l) in [y, x([0.0; 3]), line].iter().enumerate() {
            flat[6 * i..6 * i + 3].copy_from_slice(&l.direction());
            flat[6 * i + 3..6 * i + 6].copy_from_slice(&l.moment());
        }
        assert_eq!(
            hmd_runtime::axes_flags(&flat),
            (hmd_runtime::AXES_U1_U2 | hmd_runtime::AXES_U2_U3) as f64,
            "moment {bad_moment}"
        );
    }
}

#[test]
fn target_errors() {
    // Not orthogonal: one coefficient of R off by 0.1 gives (R R^T - I)[0][1] = 0.1 eps^2.
    let mut t = DualTensor::<f64, 3>::identity();
    t.0[0][1].re.c[2] = 0.1;
    let e = HyperState::from_tensor(t).unwrap_err();
    assert_eq!(
        e,
        TargetError::NotOrthogonal {
            row: 0,
            col: 1,
            part: "re",
            coefficient: 2,
            value: 0.1,
            tolerance: 1e-9
        }
    );
    assert!(
        e.to_string().contains("(R R^T - I)[0][1] has re[2] = 1e-1"),
        "{e}"
    );
    // In the dual part: D = du, (R R^T)_du = D R^T + R D^T, entries (0, 2) and (2, 0).
    let mut t = DualTensor::<f64, 3>::identity();
    t.0[2][0].du.c[1] = 0.5;
    assert_eq!(
        HyperState::from_tensor(t),
        Err(TargetError::NotOrthogonal {
            row: 0,
            col: 2,
            part: "du",
            coefficient: 1,
            value: 0.5,
            tolerance: 1e-9
        })
    );
    // A target in millimetres: the translation's size does not loosen the test of the
    // rotation (R scaled by 1.0001 passed while both parts were compared to one scale).
    let p = [1000.0, -700.0, 400.0];
    let skew = [[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]];
    let mut t = DualTensor::<f64, 1>::identity();
    for (i, row) in skew.iter().enumerate() {
        for (j, d) in row.iter().enumerate() {
            t.0[i][j].du.c[0] = *d; // D = [p]x R with R = I
        }
    }
    assert!(HyperState::from_tensor(t).is_ok(), "a proper pose in mm");
    for i in 0..3 {
        for j in 0..3 {
            t.0[i][j].re.c[0] *= 1.0001;
            t.0[i][j].du.c[0] *= 1.0001;
        }
    }
    assert!(
        matches!(
            HyperState::from_tensor(t),
            Err(TargetError::NotOrthogonal { part: "re", .. })
        ),
        "a scaled rotation in mm: {:?}",
        HyperState::from_tensor(t)
    );
    // With a looser tolerance the same tensor passes.
    let mut t = DualTensor::<f64, 3>::identity();
    t.0[0][1].re.c[2] = 1e-6;
    assert!(HyperState::from_tensor(t).is_err());
    assert!(HyperState::from_tensor_with_tolerance(t, 1e-5).is_ok());
    // A NaN tolerance counts as 0, it does not accept everything.
    assert!(HyperState::from_tensor_with_tolerance(t, f64::NAN).is_err());
    assert!(
        HyperState::from_tensor_with_tolerance(DualTensor::<f64, 3>::identity(), f64::NAN).is_ok()
    );
    // Not finite.
    let mut t = DualTensor::<f64, 3>::identity();
    t.0[1][2].du.c[1] = f64::NAN;
    assert_eq!(
        HyperState::from_tensor(t),
        Err(TargetError::NotFinite { row: 1, col: 2 })
    );
    let mut t = DualTensor::<f64, 3>::identity();
    t.0[2][0].re.c[0] = f64::NEG_INFINITY;
    assert_eq!(
        HyperState::from_tensor(t),
        Err(TargetError::NotFinite { row: 2, col: 0 })
    );
    // Improper: a reflection is orthogonal but not a rotation.
    let mut t = DualTensor::<f64, 3>::identity();
    t.0[2][2] = Hmd::constant(-1.0);
    assert_eq!(
        HyperState::from_tensor(t),
        Err(TargetError::Improper { det: -1.0 })
    );
    // Pose derivatives: wrong count, and last rows that are not homogeneous.
    let g = [Matrix4::identity(), Matrix4::zeros()];
    assert_eq!(
        HyperState::<3>::from_pose_derivatives(&g),
        Err(TargetError::WrongCount {
            expected: 3,
            found: 2
        })
    );
    assert_eq!(
        HyperState::<1>::from_pose_derivatives(&[]),
        Err(TargetError::WrongCount {
            expected: 1,
            found: 0
        })
    );
    let mut g0 = Matrix4::identity();
    g0[(3, 3)] = 2.0;
    assert_eq!(
        HyperState::<2>::from_pose_derivatives(&[g0, Matrix4::zeros()]),
        Err(TargetError::NotHomogeneous { derivative: 0 })
    );
    assert_eq!(
        HyperState::<2>::from_pose_derivatives(&[Matrix4::identity(), Matrix4::identity()]),
        Err(TargetError::NotHomogeneous { derivative: 1 })
    );
    let mut g1 = Matrix4::zeros();
    g1[(3, 0)] = f64::NAN;
    assert_eq!(
        HyperState::<2>::from_pose_derivatives(&[Matrix4::identity(), g1]),
        Err(TargetError::NotHomogeneous { derivative: 1 })
    );
    // A NaN rotation entry (i, j) is reported at tensor entry (i, j); a NaN translation
    // spreads through (rho x) R, so only the first tensor entry it reaches is named.
    let mut g1 = Matrix4::zeros();
    g1[(1, 2)] = f64::NAN;
    assert_eq!(
        HyperState::<2>::from_pose_derivatives(&[Matrix4::identity(), g1]),
        Err(TargetError::NotFinite { row: 1, col: 2 })
    );
    let mut g1 = Matrix4::zeros();
    g1[(1, 3)] = f64::NAN;
    assert!(matches!(
        HyperState::<2>::from_pose_derivatives(&[Matrix4::identity(), g1]),
        Err(TargetError::NotFinite { .. })
    ));
}

fn only_cleared(status: Status, flag: Status) -> bool {
    !status.contains(flag)
}

#[test]
fn unreachable_target() {
    // R = rotation about z by 90 degrees: x . R x = 0 < cos 60deg, out of range (Eq. 21).
    let chain = thirty_degree_chain();
    let pose = Isometry3::new(
        Vector3::new(0.3, -0.2, 0.5),
        Vector3::z() * 90f64.to_radians(),
    );
    let target = HyperState::<1>::from_pose(&pose);
    let sol = chain.inverse(&target);
    for b in &sol.branches {
        assert!(only_cleared(b.status, Status::REACHABLE), "{}", b.status);
        assert!(b.status.contains(Status::NONDEGENERATE), "{}", b.status);
        assert_eq!(b.status.check(), Err(IkError::Unreachable));
    }
    // The same at order 3 through the raw kernel.
    let target = HyperState::<4>::from_pose(&pose);
    let (_, status) = chain.inverse_kernel(target.tensor());
    for s in status {
        assert_eq!(s & Status::REACHABLE.0, 0, "{s:#b}");
        assert_eq!(Status(s).check(), Err(IkError::Unreachable));
    }
    // Just inside the range it is reachable: x . R x = cos 50deg.
    let pose = Isometry3::new(Vector3::zeros(), Vector3::z() * 50f64.to_radians());
    let sol = chain.inverse(&HyperState::<1>::from_pose(&pose));
    assert!(sol.branches.iter().all(|b| b.status.is_valid()));
}

#[test]
fn singular_target() {
    // alpha2 at the extremum of a cos alpha2 + b sin alpha2 (Eq. 24): c = sqrt(a^2 + b^2),
    // d = 0 (Eq. 29), the branches coincide.
    let chain = paper_chain();
    let [u1, u2, u3] = chain.lines().map(|l| l.direction());
    let a = dot(cross(u2, u1), cross(u2, u3));
    let b = dot(u1, cross(u2, u3));
    let alpha2 = b.atan2(a);
    let joints = [
        Hmd::<f64, 1>::from_dual(0.4, 0.3),
        Hmd::from_dual(alpha2, -0.2),
        Hmd::from_dual(-0.7, 0.1),
    ];
    let sol = chain.inverse(&chain.forward(&joints));
    for br in &sol.branches {
        assert!(only_cleared(br.status, Status::REGULAR), "{}", br.status);
        assert!(br.status.contains(Status::REACHABLE), "{}", br.status);
        assert!(br.status.contains(Status::NONDEGENERATE), "{}", br.status);
        assert_eq!(br.status.check(), Err(IkError::Singular));
    }
    // At order 3 with a moving alpha2 the higher coefficients are not defined there.
    let joints = [
        Hmd::<f64, 4>::from_coefficients([0.4, 0.1, 0.2, 0.0], [0.3, 0.0, 0.1, 0.0]),
        Hmd::from_coefficients([alpha2, 0.5, -0.1, 0.2], [-0.2, 0.1, 0.0, 0.3]),
        Hmd::from_coefficients([-0.7, 0.2, 0.0, 0.1], [0.1, 0.0, 0.2, 0.0]),
    ];
    let (_, status) = chain.inverse_kernel(chain.forward(&joints).tensor());
    for s in status {
        assert_eq!(s & Status::REGULAR.0, 0, "{s:#b}");
        assert_eq!(Status(s).check(), Err(IkError::Singular));
    }
}

#[test]
fn degenerate_target() {
    // Zero joints: R = I, R u3 = x = u1 (Eq. 22 fails).
    let chain = thirty_degree_chain();
    for b in &chain
        .inverse(&HyperState::<1>::from_pose(&Isometry3::identity()))
        .branches
    {
        assert!(
            only_cleared(b.status, Status::NONDEGENERATE),
            "{}",
            b.status
        );
        assert!(b.status.contains(Status::REACHABLE), "{}", b.status);
        assert_eq!(b.status.check(), Err(IkError::Degenerate));
    }
    let (_, status) =
        chain.inverse_kernel(HyperState::<4>::from_pose(&Isometry3::identity()).tensor());
    for s in status {
        assert_eq!(s & Status::NONDEGENERATE.0, 0, "{s:#b}");
        assert_eq!(Status(s).check(), Err(IkError::Degenerate));
    }
}

#[test]
fn raw_kernel_on_garbage_sets_flags() {
    // The raw kernel takes any tensor; NaN input clears FINITE and does not panic.
    let chain = paper_chain();
    let mut t = DualTensor::<f64, 4>::identity();
    t.0[1][1].re.c[2] = f64::NAN;
    let (_, status) = chain.inverse_kernel(&t);
    for s in status {
        assert_eq!(s & Status::FINITE.0, 0, "{s:#b}");
        assert!(Status(s).check().is_err());
    }
    // A valid status checks out.
    assert_eq!(Status::VALID.check(), Ok(()));
    assert_eq!(
        Status(Status::VALID.0 & !Status::FINITE.0).check(),
        Err(IkError::NotFinite)
    );
}
