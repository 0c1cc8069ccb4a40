//! Pose <-> orthogonal dual tensor (Eq. 5), checked against nalgebra directly.

use hmd_runtime::nalgebra::{Isometry3, Matrix3, Matrix4, Vector3};
use hmd_runtime::{DualTensor, HyperState, TargetError};

fn skew(v: Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[test]
fn isometry_to_dual_tensor_is_eq5_and_round_trips() {
    let pose = Isometry3::new(Vector3::new(0.3, -1.2, 2.5), Vector3::new(0.4, -0.7, 1.1));
    let t = DualTensor::<f64, 3>::from_isometry(&pose);
    let r = pose.rotation.to_rotation_matrix().into_inner();
    let d = skew(pose.translation.vector) * r; // Eq. 5: dual part (rho x) R
    for i in 0..3 {
        for j in 0..3 {
            let e = t.0[i][j];
            assert!((e.re.c[0] - r[(i, j)]).abs() < 1e-15);
            assert!((e.du.c[0] - d[(i, j)]).abs() < 1e-14);
            assert!(e.re.c[1..].iter().chain(&e.du.c[1..]).all(|&x| x == 0.0));
        }
    }
    let back = t.to_homogeneous();
    assert!((back - pose.to_homogeneous()).abs().max() < 1e-14);

    let h = HyperState::<3>::from_homogeneous(&pose.to_homogeneous()).unwrap();
    assert_eq!(
        *h.tensor(),
        HyperState::<3>::from_pose(&pose).tensor().clone()
    );
    assert!(
        (h.pose().to_homogeneous() - pose.to_homogeneous())
            .abs()
            .max()
            < 1e-14
    );
}

#[test]
fn non_rigid_matrices_are_rejected() {
    let mut g = Matrix4::identity();
    g[(0, 0)] = 2.0;
    assert!(matches!(
        HyperState::<2>::from_homogeneous(&g),
        Err(TargetError::NotOrthogonal { row: 0, col: 0, .. })
    ));
    let mut g = Matrix4::identity();
    g[(3, 0)] = 1.0;
    assert_eq!(
        HyperState::<2>::from_homogeneous(&g),
        Err(TargetError::NotHomogeneous { derivative: 0 })
    );
    let mut g = Matrix4::identity();
    g[(2, 2)] = -1.0; // a reflection
    assert!(matches!(
        HyperState::<1>::from_homogeneous(&g),
        Err(TargetError::Improper { .. })
    ));
}
