//! The hyper-state (Section 2-3): automatic differentiation of a pose-valued function of
//! time (Eq. 13) against analytic pose derivatives and against finite differences; the
//! invariants `a_k`, `Phi_k` (Eq. 2) and the k-th acceleration of a point (Eq. 1).

use core::f64::consts::FRAC_PI_2;
use hmd_runtime::nalgebra::{Matrix3, Matrix4, Rotation3, Unit, Vector3};
use hmd_runtime::{DualTensor, Hmd, HyperState, Line, Multidual};

/// `eps0 x`: a pure translation as a dual angle.
fn eps0<const K: usize>(x: Hmd<f64, K>) -> Hmd<f64, K> {
    Hmd::new(Multidual::zero(), x.re)
}

fn max_diff<const K: usize>(a: &DualTensor<f64, K>, b: &DualTensor<f64, K>) -> f64 {
    hmd_runtime::residual(a, b)
}

// Motion A: rotation about z by w t, translation (v t, t^2, 0).
const W: f64 = 1.7;
const V: f64 = -0.6;

fn motion_a<const K: usize>(t: Hmd<f64, K>) -> DualTensor<f64, K> {
    let x = Line::new([1.0, 0.0, 0.0], [0.0; 3]).unwrap();
    let y = Line::new([0.0, 1.0, 0.0], [0.0; 3]).unwrap();
    let z = Line::new([0.0, 0.0, 1.0], [0.0; 3]).unwrap();
    x.screw(&eps0(t.scale(V)))
        .mul_tensor(&y.screw(&eps0(t * t)))
        .mul_tensor(&z.screw(&t.scale(W)))
}

/// The k-th time derivative of motion A's 4 x 4 pose, by hand.
fn motion_a_derivative(t: f64, k: usize) -> Matrix4<f64> {
    let th = W * t + k as f64 * FRAC_PI_2;
    let wk = W.powi(k as i32);
    let (s, c) = th.sin_cos();
    let mut g = Matrix4::zeros();
    g[(0, 0)] = wk * c;
    g[(0, 1)] = -wk * s;
    g[(1, 0)] = wk * s;
    g[(1, 1)] = wk * c;
    let rho = match k {
        0 => [V * t, t * t, 0.0],
        1 => [V, 2.0 * t, 0.0],
        2 => [0.0, 2.0, 0.0],
        _ => [0.0; 3],
    };
    for i in 0..3 {
        g[(i, 3)] = rho[i];
    }
    if k == 0 {
        g[(2, 2)] = 1.0;
        g[(3, 3)] = 1.0;
    }
    g
}

#[test]
fn automatic_differentiation_matches_analytic_derivatives() {
    const K: usize = 7;
    for t0 in [0.0, 0.4, -1.3] {
        let ad = HyperState::<K>::from_time_function(t0, motion_a).unwrap();
        let g: Vec<Matrix4<f64>> = (0..K).map(|k| motion_a_derivative(t0, k)).collect();
        let analytic = HyperState::<K>::from_pose_derivatives(&g).unwrap();
        let e = max_diff(ad.tensor(), analytic.tensor());
        assert!(e < 1e-12, "t0 = {t0}: AD vs analytic {e:e}");
        // And back: the pose derivatives of the hyper-state are the analytic ones.
        for (k, (got, want)) in ad.pose_derivatives().iter().zip(&g).enumerate() {
            let e = (got - want).abs().max();
            assert!(
                e < 1e-11 * W.powi(k as i32).max(1.0),
                "t0 = {t0}, g^({k}): {e:e}"
            );
        }
        let pose = ad.pose().to_homogeneous();
        assert!((pose - g[0]).abs().max() < 1e-12);
    }
}

// Motion B: a product of two screws about skew lines with trigonometric time laws.
fn laws<const K: usize>(t: Hmd<f64, K>) -> [Hmd<f64, K>; 4] {
    [
        t.scale(1.3).sin().scale(0.8) + t.scale(0.4),
        t.scale(0.7).cos().scale(-0.5),
        (t * t).scale(0.3) - t.scale(0.9).exp().scale(0.2),
        t.scale(2.1).sin().scale(0.25),
    ]
}

const L1: ([f64; 3], [f64; 3]) = ([0.3, -0.5, 0.8], [0.4, 0.2, -0.7]);
const L2: ([f64; 3], [f64; 3]) = ([-0.6, 0.1, 0.4], [-0.3, 0.9, 0.5]);

fn motion_b<const K: usize>(t: Hmd<f64, K>) -> DualTensor<f64, K> {
    let [th1, d1, th2, d2] = laws(t);
    let l1 = Line::through_point(L1.0, L1.1).unwrap();
    let l2 = Line::through_point(L2.0, L2.1).unwrap();
    let a = Hmd::new(th1.re, d1.re);
    let b = Hmd::new(th2.re, d2.re);
    l1.screw(&a).mul_tensor(&l2.screw(&b))
}

/// Motion B in plain f64: rotation by theta about the axis through q, then d along it.
fn motion_b_f64(t: f64) -> Matrix4<f64> {
    let [th1, d1, th2, d2] = laws::<1>(Hmd::constant(t)).map(|h| h.re.c[0]);
    let screw = |(u, q): ([f64; 3], [f64; 3]), th: f64, d: f64| {
        let u = Unit::new_normalize(Vector3::from(u));
        let r = Rotation3::from_axis_angle(&u, th).into_inner();
        let q = Vector3::from(q);
        let p = (Matrix3::identity() - r) * q + u.into_inner() * d;
        let mut g = Matrix4::identity();
        g.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        g.fixed_view_mut::<3, 1>(0, 3).copy_from(&p);
        g
    };
    screw(L1, th1, d1) * screw(L2, th2, d2)
}

/// Derivatives 0..=3 of a matrix function: central differences with a Richardson step.
fn fd_matrix(g: impl Fn(f64) -> Matrix4<f64>, t0: f64) -> [Matrix4<f64>; 4] {
    let d1 = |h: f64| (g(t0 + h) - g(t0 - h)) / (2.0 * h);
    let d2 = |h: f64| (g(t0 + h) - g(t0) * 2.0 + g(t0 - h)) / (h * h);
    let d3 = |h: f64| {
        (g(t0 + 2.0 * h) - g(t0 + h) * 2.0 + g(t0 - h) * 2.0 - g(t0 - 2.0 * h)) / (2.0 * h * h * h)
    };
    let rich = |d: &dyn Fn(f64) -> Matrix4<f64>, h: f64| (d(h / 2.0) * 4.0 - d(h)) / 3.0;
    [g(t0), rich(&d1, 2e-3), rich(&d2, 1e-2), rich(&d3, 1e-2)]
}

#[test]
fn automatic_differentiation_matches_finite_differences() {
    const K: usize = 4;
    for t0 in [0.0, 0.6, -0.9] {
        let ad = HyperState::<K>::from_time_function(t0, motion_b).unwrap();
        let g = fd_matrix(motion_b_f64, t0);
        for (k, (got, want)) in ad.pose_derivatives().iter().zip(&g).enumerate() {
            let tol = [1e-14, 1e-8, 1e-7, 1e-6][k] * want.abs().max().max(1.0);
            let e = (got - want).abs().max();
            assert!(e < tol, "t0 = {t0}, g^({k}): AD vs FD {e:e}");
        }
        // The HMD tensor of Eq. 5 built from the FD derivatives is close to the AD one.
        let f = [1.0, 1.0, 2.0, 6.0];
        let rot = [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                Multidual::from_coefficients(core::array::from_fn(|k| g[k][(i, j)] / f[k]))
            })
        });
        let pos = [0, 1, 2]
            .map(|i| Multidual::from_coefficients(core::array::from_fn(|k| g[k][(i, 3)] / f[k])));
        let fd = DualTensor::from_rotation_translation(&rot, &pos);
        let e = max_diff(ad.tensor(), &fd);
        assert!(e < 1e-6, "t0 = {t0}: AD tensor vs FD tensor {e:e}");
    }
}

#[test]
fn invariants_and_point_accelerations() {
    const K: usize = 4;
    let r_body = Vector3::new(0.7, -1.1, 0.4);
    for t0 in [0.0, 0.6, -0.9] {
        let hs = HyperState::<K>::from_time_function(t0, motion_b).unwrap();
        let inv = hs.invariants();
        let g = fd_matrix(motion_b_f64, t0);
        let rot = |m: &Matrix4<f64>| m.fixed_view::<3, 3>(0, 0).into_owned();
        let pos = |m: &Matrix4<f64>| m.fixed_view::<3, 1>(0, 3).into_owned();
        let r0 = rot(&g[0]);
        let rho = pos(&g[0]);
        // The point's trajectory p(t) = R(t) r_b + rho(t), in f64, differenced.
        let p_now = r0 * r_body + rho;
        let p_fd = fd_matrix(
            |t| {
                let m = motion_b_f64(t);
                let p = rot(&m) * r_body + pos(&m);
                let mut out = Matrix4::zeros();
                out.fixed_view_mut::<3, 1>(0, 0).copy_from(&p);
                out
            },
            t0,
        );
        for k in 1..K {
            let tol = [0.0, 1e-8, 1e-7, 1e-6][k];
            // Eq. 2: Phi_k = R^(k) R^T, a_k = rho^(k) - Phi_k rho.
            let phi = rot(&g[k]) * r0.transpose();
            let a = pos(&g[k]) - phi * rho;
            let phi_got = Matrix3::from_fn(|i, j| inv.phi[k][i][j]);
            let a_got = Vector3::from(inv.a[k]);
            assert!(
                (phi_got - phi).abs().max() < tol * phi.abs().max().max(1.0),
                "Phi_{k}"
            );
            assert!(
                (a_got - a).abs().max() < tol * a.abs().max().max(1.0),
                "a_{k}"
            );
            // Eq. 1: the k-th acceleration of the point now at p.
            let acc = inv.acceleration(k, p_now.into()).unwrap();
            let want = p_fd[k].fixed_view::<3, 1>(0, 0).into_owned();
            let e = (Vector3::from(acc) - want).abs().max();
            assert!(
                e < tol * want.abs().max().max(1.0),
                "t0 = {t0}: a_r^[{k}] off by {e:e}"
            );
        }
        let phi0 = Matrix3::from_fn(|i, j| inv.phi[0][i][j]);
        assert!(
            (phi0 - Matrix3::identity()).abs().max() < 1e-14,
            "Phi_0 = I"
        );
        assert_eq!(inv.a[0], [0.0; 3], "a_0 = 0");
        // Out of range orders are None, not a panic.
        assert_eq!(inv.acceleration(K, [0.0; 3]), None);
    }
}
