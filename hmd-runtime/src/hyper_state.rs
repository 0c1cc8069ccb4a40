//! The hyper-state of rigid-body motion (Section 2-3): the HMD tensor of a pose and its
//! time derivatives, its invariants `a_k`, `Phi_k` and the higher-order accelerations.

use crate::{DualTensor, Hmd, Multidual, Real};
use core::fmt;
use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Default tolerance of the orthogonality test `R R^T = I`, relative to the square of
/// the target's largest coefficient (at least 1).
pub const ORTHOGONALITY_TOL: f64 = 1e-9;

/// What is wrong with a target hyper-state.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetError {
    /// An entry of the tensor has a NaN or infinite coefficient.
    NotFinite {
        /// Row, 0-based.
        row: usize,
        /// Column, 0-based.
        col: usize,
    },
    /// `R R^T - I` is not zero within the tolerance.
    NotOrthogonal {
        /// Row of the worst entry of `R R^T - I`, 0-based.
        row: usize,
        /// Column, 0-based.
        col: usize,
        /// `"re"` or `"du"`.
        part: &'static str,
        /// Coefficient index k (of eps^k).
        coefficient: usize,
        /// The value found.
        value: f64,
        /// The tolerance it exceeded.
        tolerance: f64,
    },
    /// The rotation is a reflection: `det Re(R) < 0`.
    Improper {
        /// The determinant found.
        det: f64,
    },
    /// The number of pose derivatives is not the order plus one.
    WrongCount {
        /// Expected (K = order + 1).
        expected: usize,
        /// Found.
        found: usize,
    },
    /// A pose derivative's last row is not `[0 0 0 1]` (pose) or `[0 0 0 0]` (derivatives).
    NotHomogeneous {
        /// Which derivative, 0 for the pose itself.
        derivative: usize,
    },
}

impl fmt::Display for TargetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TargetError::NotFinite { row, col } => {
                write!(f, "target entry [{row}][{col}] has a coefficient that is not finite")
            }
            TargetError::NotOrthogonal { row, col, part, coefficient, value, tolerance } => write!(
                f,
                "target is not orthogonal: (R R^T - I)[{row}][{col}] has {part}[{coefficient}] = {value:e} \
                 (tolerance {tolerance:e})"
            ),
            TargetError::Improper { det } => {
                write!(f, "target rotation is improper: det = {det} (a reflection)")
            }
            TargetError::WrongCount { expected, found } => write!(
                f,
                "expected {expected} pose matrices (g, g', ..., one per order plus the pose), got {found}"
            ),
            TargetError::NotHomogeneous { derivative } => write!(
                f,
                "pose derivative {derivative}: the last row must be [0 0 0 {}]",
                if *derivative == 0 { 1 } else { 0 }
            ),
        }
    }
}

impl core::error::Error for TargetError {}

impl<T: Real, const K: usize> DualTensor<T, K> {
    /// The orthogonal HMD tensor `(I + eps0 rho x) R` (Eq. 5, 13) from multidual rotation
    /// and translation (each a truncated Taylor series in time).
    pub fn from_rotation_translation(
        rotation: &[[Multidual<T, K>; 3]; 3],
        translation: &[Multidual<T, K>; 3],
    ) -> Self {
        let [x, y, z] = *translation;
        let o = Multidual::zero();
        let s = [[o, -z, y], [z, o, -x], [-y, x, o]];
        DualTensor([0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let mut du = Multidual::zero();
                for (k, sk) in s[i].iter().enumerate() {
                    du += sk.mul_md(&rotation[k][j]);
                }
                Hmd::new(rotation[i][j], du)
            })
        }))
    }

    /// The multidual rotation `R` and translation `rho` of the tensor: `(rho x) = D R^T`.
    pub fn rotation_translation(&self) -> ([[Multidual<T, K>; 3]; 3], [Multidual<T, K>; 3]) {
        let r = self.0.map(|row| row.map(|x| x.re));
        let mut s = [[Multidual::zero(); 3]; 3];
        for (i, si) in s.iter_mut().enumerate() {
            for (j, sij) in si.iter_mut().enumerate() {
                for (x, rjk) in self.0[i].iter().zip(&r[j]) {
                    *sij += x.du.mul_md(rjk);
                }
            }
        }
        let half = T::from_f64(0.5);
        let rho = [
            (s[2][1] - s[1][2]).scale(half),
            (s[0][2] - s[2][0]).scale(half),
            (s[1][0] - s[0][1]).scale(half),
        ];
        (r, rho)
    }
}

impl<const K: usize> DualTensor<f64, K> {
    /// The orthogonal dual tensor `(I + eps0 rho x) R` of a pose (Eq. 5), at rest (every
    /// eps^k coefficient with k > 0 zero).
    pub fn from_isometry(pose: &Isometry3<f64>) -> Self {
        HyperState::<K>::from_pose(pose).tensor
    }

    /// The pose at the instant (the eps^0 coefficients, Eq. 5) as a 4 x 4 homogeneous
    /// matrix `[[R, rho], [0, 1]]`, with `(rho x) = D R^T` from the dual part D.
    pub fn to_homogeneous(&self) -> Matrix4<f64> {
        let (r, p) = self.rotation_translation();
        let mut m = Matrix4::identity();
        for i in 0..3 {
            for j in 0..3 {
                m[(i, j)] = r[i][j].c[0];
            }
            m[(i, 3)] = p[i].c[0];
        }
        m
    }
}

/// A validated target: an orthogonal HMD tensor (Eq. 13, 14), the hyper-state of a
/// rigid-body motion up to order `K - 1` at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HyperState<const K: usize> {
    tensor: DualTensor<f64, K>,
}

/// The invariants of a hyper-state as time derivatives (Eq. 2, 15, 16): index k holds
/// `a_k` and `Phi_k = R^(k) R^T`; index 0 holds `a_0 = 0` and `Phi_0 = I`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Invariants<const K: usize> {
    /// `a_k = rho^(k) - Phi_k rho`.
    pub a: [[f64; 3]; K],
    /// `Phi_k = R^(k) R^T`, row major.
    pub phi: [[[f64; 3]; 3]; K],
}

impl<const K: usize> Invariants<K> {
    /// The k-th order acceleration of the body point now at `r` (Eq. 1):
    /// `a_r^[k] = a_k + Phi_k r` (k = 1 is the velocity, 2 the acceleration, ...).
    pub fn acceleration(&self, k: usize, r: [f64; 3]) -> Option<[f64; 3]> {
        let (a, p) = (self.a.get(k)?, self.phi.get(k)?);
        Some([0, 1, 2].map(|i| a[i] + p[i][0] * r[0] + p[i][1] * r[1] + p[i][2] * r[2]))
    }
}

fn factorials<const K: usize>() -> [f64; K] {
    let mut f = [1.0; K];
    for k in 1..K {
        f[k] = f[k - 1] * k as f64;
    }
    f
}

impl<const K: usize> HyperState<K> {
    /// The order n = K - 1.
    pub const ORDER: usize = K - 1;

    /// Validates an HMD tensor: finite, orthogonal (`R R^T = I` to every coefficient,
    /// within [`ORTHOGONALITY_TOL`]) and proper.
    pub fn from_tensor(tensor: DualTensor<f64, K>) -> Result<Self, TargetError> {
        Self::from_tensor_with_tolerance(tensor, ORTHOGONALITY_TOL)
    }

    /// As [`HyperState::from_tensor`] with a chosen orthogonality tolerance.
    pub fn from_tensor_with_tolerance(
        tensor: DualTensor<f64, K>,
        tolerance: f64,
    ) -> Result<Self, TargetError> {
        // Scales of the rotation parts (re) and of the dual parts (du, lengths): R R^T - I
        // is compared relative to re_scale^2 in its real part and to re_scale du_scale in
        // its dual part (R D^T + D R^T), so that a target in millimetres does not loosen
        // the test of its rotation.
        let (mut re_scale, mut du_scale) = (1.0f64, 1.0f64);
        // The rotation parts first: a bad rotation entry is named where it is, even when
        // the product (rho x) R has spread it into the dual parts of other entries.
        for part in [0, 1] {
            for (e, x) in tensor.0.iter().flatten().enumerate() {
                let (m, scale) = if part == 0 {
                    (&x.re, &mut re_scale)
                } else {
                    (&x.du, &mut du_scale)
                };
                for v in m.c.iter() {
                    if !v.is_finite() {
                        return Err(TargetError::NotFinite {
                            row: e / 3,
                            col: e % 3,
                        });
                    }
                    *scale = scale.max(v.abs());
                }
            }
        }
        // A NaN tolerance would accept anything: it counts as 0 (exact).
        // Compared relative to the scales (divided, never multiplied, so that huge
        // coefficients cannot overflow the tolerance to infinity and pass anything); a
        // non-finite entry of R R^T - I always fails.
        let rel_tol = tolerance.max(0.0);
        let err = tensor
            .mul_tensor(&tensor.transpose())
            .sub(&DualTensor::identity());
        let mut worst: Option<TargetError> = None;
        let mut worst_value = rel_tol;
        for (e, x) in err.0.iter().flatten().enumerate() {
            for (part, m, second) in [("re", &x.re, re_scale), ("du", &x.du, du_scale)] {
                for (k, v) in m.c.iter().enumerate() {
                    let rel = v.abs() / re_scale / second;
                    if rel.is_nan() || rel > worst_value {
                        worst_value = if rel.is_nan() { f64::INFINITY } else { rel };
                        worst = Some(TargetError::NotOrthogonal {
                            row: e / 3,
                            col: e % 3,
                            part,
                            coefficient: k,
                            value: *v,
                            tolerance: rel_tol * re_scale * second,
                        });
                    }
                }
            }
        }
        if let Some(e) = worst {
            return Err(e);
        }
        let r = tensor.real();
        let det = Matrix3::from_fn(|i, j| r[i][j]).determinant();
        if det < 0.0 {
            return Err(TargetError::Improper { det });
        }
        Ok(HyperState { tensor })
    }

    /// Wraps a tensor known to be orthogonal (the output of forward kinematics).
    pub(crate) fn from_tensor_unchecked(tensor: DualTensor<f64, K>) -> Self {
        HyperState { tensor }
    }

    /// A pose at rest (every derivative zero).
    pub fn from_pose(pose: &Isometry3<f64>) -> Self {
        let m = pose.to_homogeneous();
        let rot = [0, 1, 2].map(|i| [0, 1, 2].map(|j| Multidual::constant(m[(i, j)])));
        let pos = [0, 1, 2].map(|i| Multidual::constant(m[(i, 3)]));
        HyperState {
            tensor: DualTensor::from_rotation_translation(&rot, &pos),
        }
    }

    /// A pose at rest from a 4 x 4 homogeneous matrix, validated (last row `[0 0 0 1]`,
    /// orthogonal, proper).
    pub fn from_homogeneous(g: &Matrix4<f64>) -> Result<Self, TargetError> {
        let mut g_k = [Matrix4::zeros(); K];
        g_k[0] = *g;
        Self::from_pose_derivatives(&g_k)
    }

    /// The hyper-state of a pose and its time derivatives `g, g', ..., g^(n)`, 4 x 4
    /// homogeneous matrices (Eq. 3-6). There must be exactly K of them.
    ///
    /// A NaN or infinite rotation entry (i, j) of any `g^(k)` is reported as
    /// [`TargetError::NotFinite`] at entry (i, j); a bad translation, which enters the dual
    /// parts through `(rho x) R`, at the first tensor entry it reaches.
    pub fn from_pose_derivatives(g: &[Matrix4<f64>]) -> Result<Self, TargetError> {
        if g.len() != K {
            return Err(TargetError::WrongCount {
                expected: K,
                found: g.len(),
            });
        }
        for (k, gk) in g.iter().enumerate() {
            let last = if k == 0 { 1.0 } else { 0.0 };
            let ok = (0..3).all(|j| gk[(3, j)] == 0.0) && gk[(3, 3)] == last;
            if !ok {
                return Err(TargetError::NotHomogeneous { derivative: k });
            }
        }
        let f = factorials::<K>();
        let rot = [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                Multidual::from_coefficients(core::array::from_fn(|k| g[k][(i, j)] / f[k]))
            })
        });
        let pos = [0, 1, 2]
            .map(|i| Multidual::from_coefficients(core::array::from_fn(|k| g[k][(i, 3)] / f[k])));
        Self::from_tensor(DualTensor::from_rotation_translation(&rot, &pos))
    }

    /// The hyper-state by automatic differentiation: evaluates a pose-valued function of
    /// time, written in HMD arithmetic, at `t0 + eps` (the differential transform, Eq. 13).
    ///
    /// A rotation about z by `2 t` and a translation `t^2` along x, up to jerk (order 3):
    ///
    /// ```
    /// use hmd_runtime::{Hmd, HyperState, Line, Multidual};
    ///
    /// let x = Line::new([1.0, 0.0, 0.0], [0.0; 3])?;
    /// let z = Line::new([0.0, 0.0, 1.0], [0.0; 3])?;
    /// let motion = HyperState::<4>::from_time_function(0.5, |t: Hmd<f64, 4>| {
    ///     // A translation s along a line is the screw of the dual angle eps0 s.
    ///     let shift = Hmd::new(Multidual::zero(), (t * t).re);
    ///     x.screw(&shift).mul_tensor(&z.screw(&t.scale(2.0)))
    /// })?;
    /// let g = motion.pose_derivatives();
    /// assert!((g[1][(0, 3)] - 1.0).abs() < 1e-12); // d/dt t^2 = 2 t = 1 at t = 0.5
    /// assert!((g[2][(0, 3)] - 2.0).abs() < 1e-12);
    /// assert!((g[1][(1, 0)] - 2.0 * 1f64.cos()).abs() < 1e-12); // d/dt sin(2 t)
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_time_function<F>(t0: f64, pose: F) -> Result<Self, TargetError>
    where
        F: FnOnce(Hmd<f64, K>) -> DualTensor<f64, K>,
    {
        Self::from_tensor(pose(Hmd::variable(t0)))
    }

    /// The HMD tensor.
    pub fn tensor(&self) -> &DualTensor<f64, K> {
        &self.tensor
    }

    /// The pose and its time derivatives `g, g', ..., g^(n)`.
    pub fn pose_derivatives(&self) -> [Matrix4<f64>; K] {
        let (r, p) = self.tensor.rotation_translation();
        let f = factorials::<K>();
        core::array::from_fn(|k| {
            let mut m = Matrix4::zeros();
            for i in 0..3 {
                for j in 0..3 {
                    m[(i, j)] = r[i][j].c[k] * f[k];
                }
                m[(i, 3)] = p[i].c[k] * f[k];
            }
            if k == 0 {
                m[(3, 3)] = 1.0;
            }
            m
        })
    }

    /// The pose at the instant, as an isometry.
    pub fn pose(&self) -> Isometry3<f64> {
        let g = self.pose_derivatives()[0];
        let r = Matrix3::from_fn(|i, j| g[(i, j)]);
        let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        Isometry3::from_parts(Translation3::new(g[(0, 3)], g[(1, 3)], g[(2, 3)]), rot)
    }

    /// The invariants `a_k`, `Phi_k` (Eq. 2, 14-16), as time derivatives.
    pub fn invariants(&self) -> Invariants<K> {
        let (r, p) = self.tensor.rotation_translation();
        let f = factorials::<K>();
        let r0 = Matrix3::from_fn(|i, j| r[i][j].c[0]);
        let p0 = Vector3::new(p[0].c[0], p[1].c[0], p[2].c[0]);
        let mut inv = Invariants {
            a: [[0.0; 3]; K],
            phi: [[[0.0; 3]; 3]; K],
        };
        for (k, &fk) in f.iter().enumerate() {
            let rk = Matrix3::from_fn(|i, j| r[i][j].c[k] * fk);
            let pk = Vector3::new(p[0].c[k], p[1].c[k], p[2].c[k]) * fk;
            let phi = rk * r0.transpose();
            let a = if k == 0 {
                Vector3::zeros()
            } else {
                pk - phi * p0
            };
            for i in 0..3 {
                inv.a[k][i] = a[i];
                for j in 0..3 {
                    inv.phi[k][i][j] = phi[(i, j)];
                }
            }
        }
        inv
    }
}
