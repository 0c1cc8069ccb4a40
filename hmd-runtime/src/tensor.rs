//! Dual vectors and dual tensors over HMD numbers.

use crate::{Hmd, Real};

/// A dual vector: three HMD numbers (`#[repr(C)]`, 3 x 2K scalars).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualVector<T, const K: usize>(pub [Hmd<T, K>; 3]);

/// A dual tensor: 3 x 3 HMD numbers, row major (`#[repr(C)]`, 9 x 2K scalars).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualTensor<T, const K: usize>(pub [[Hmd<T, K>; 3]; 3]);

impl<T: Real, const K: usize> DualVector<T, K> {
    /// The zero vector.
    pub fn zero() -> Self {
        Self([Hmd::zero(); 3])
    }

    /// The dual vector `direction + eps0 moment` with constant coefficients.
    pub fn from_dual(re: [T; 3], du: [T; 3]) -> Self {
        Self([0, 1, 2].map(|i| Hmd::from_dual(re[i], du[i])))
    }

    /// Scalar product.
    pub fn dot(&self, b: &Self) -> Hmd<T, K> {
        self.0[0].mul_hmd(&b.0[0]) + self.0[1].mul_hmd(&b.0[1]) + self.0[2].mul_hmd(&b.0[2])
    }

    /// `self . c` for a constant dual vector `c` (no eps terms): Theta(K), not Theta(K^2).
    pub fn dot_constant(&self, c: &DualVector<T, 1>) -> Hmd<T, K> {
        self.0[0].mul_dual(c.0[0].re.c[0], c.0[0].du.c[0])
            + self.0[1].mul_dual(c.0[1].re.c[0], c.0[1].du.c[0])
            + self.0[2].mul_dual(c.0[2].re.c[0], c.0[2].du.c[0])
    }

    /// Cross product.
    pub fn cross(&self, b: &Self) -> Self {
        let a = &self.0;
        let b = &b.0;
        Self([
            a[1].mul_hmd(&b[2]) - a[2].mul_hmd(&b[1]),
            a[2].mul_hmd(&b[0]) - a[0].mul_hmd(&b[2]),
            a[0].mul_hmd(&b[1]) - a[1].mul_hmd(&b[0]),
        ])
    }

    /// Triple scalar product `<a, b, c> = a . (b x c)`.
    pub fn triple(&self, b: &Self, c: &Self) -> Hmd<T, K> {
        self.dot(&b.cross(c))
    }

    /// Dyadic product `a (x) b`.
    pub fn outer(&self, b: &Self) -> DualTensor<T, K> {
        DualTensor([0, 1, 2].map(|i| [0, 1, 2].map(|j| self.0[i].mul_hmd(&b.0[j]))))
    }

    /// The skew-symmetric tensor `(a x)`, with `(a x) b = a x b`.
    pub fn skew(&self) -> DualTensor<T, K> {
        let [x, y, z] = self.0;
        let o = Hmd::zero();
        DualTensor([[o, -z, y], [z, o, -x], [-y, x, o]])
    }

    /// Multiplication of every component by an HMD scalar.
    pub fn scale(&self, s: &Hmd<T, K>) -> Self {
        Self(self.0.map(|x| x.mul_hmd(s)))
    }

    /// Sum.
    pub fn add(&self, b: &Self) -> Self {
        Self([0, 1, 2].map(|i| self.0[i] + b.0[i]))
    }

    /// Difference.
    pub fn sub(&self, b: &Self) -> Self {
        Self([0, 1, 2].map(|i| self.0[i] - b.0[i]))
    }

    /// The real direction part `Re(re.c[0])` of each component.
    pub fn real(&self) -> [T; 3] {
        self.0.map(|x| x.real())
    }
}

impl<T: Real, const K: usize> DualTensor<T, K> {
    /// The zero tensor.
    pub fn zero() -> Self {
        Self([[Hmd::zero(); 3]; 3])
    }

    /// The sum of every coefficient, real and dual parts, row by row: finite exactly
    /// when every coefficient is finite and the sum does not overflow (how the status'
    /// FINITE bit reads a target, branch-free).
    pub fn coefficient_sum(&self) -> T {
        let mut sum = T::zero();
        for h in self.0.iter().flatten() {
            for k in 0..K {
                sum += h.re.c[k] + h.du.c[k];
            }
        }
        sum
    }

    /// The identity tensor.
    pub fn identity() -> Self {
        let mut t = Self::zero();
        for i in 0..3 {
            t.0[i][i] = Hmd::one();
        }
        t
    }

    /// Transpose.
    pub fn transpose(&self) -> Self {
        Self([0, 1, 2].map(|i| [0, 1, 2].map(|j| self.0[j][i])))
    }

    /// Tensor product `self * b`.
    pub fn mul_tensor(&self, b: &Self) -> Self {
        Self([0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                self.0[i][0].mul_hmd(&b.0[0][j])
                    + self.0[i][1].mul_hmd(&b.0[1][j])
                    + self.0[i][2].mul_hmd(&b.0[2][j])
            })
        }))
    }

    /// Tensor applied to a vector.
    pub fn mul_vector(&self, v: &DualVector<T, K>) -> DualVector<T, K> {
        DualVector([0, 1, 2].map(|i| {
            self.0[i][0].mul_hmd(&v.0[0])
                + self.0[i][1].mul_hmd(&v.0[1])
                + self.0[i][2].mul_hmd(&v.0[2])
        }))
    }

    /// Sum.
    pub fn add(&self, b: &Self) -> Self {
        Self([0, 1, 2].map(|i| [0, 1, 2].map(|j| self.0[i][j] + b.0[i][j])))
    }

    /// Difference.
    pub fn sub(&self, b: &Self) -> Self {
        Self([0, 1, 2].map(|i| [0, 1, 2].map(|j| self.0[i][j] - b.0[i][j])))
    }

    /// Multiplication of every entry by an HMD scalar.
    pub fn scale(&self, s: &Hmd<T, K>) -> Self {
        Self(self.0.map(|row| row.map(|x| x.mul_hmd(s))))
    }

    /// The real rotation part `Re(re.c[0])` of each entry.
    pub fn real(&self) -> [[T; 3]; 3] {
        self.0.map(|row| row.map(|x| x.real()))
    }

    /// Flat row-major layout of DESIGN.md: entry (i, j) at `(3 i + j) * 2K`, `re` then `du`.
    pub fn to_flat(&self, out: &mut [T]) -> Result<(), crate::LengthError> {
        crate::LengthError::check("dual tensor", 18 * K, out.len())?;
        for (e, x) in self.0.iter().flatten().enumerate() {
            out[e * 2 * K..e * 2 * K + K].copy_from_slice(&x.re.c);
            out[e * 2 * K + K..(e + 1) * 2 * K].copy_from_slice(&x.du.c);
        }
        Ok(())
    }

    /// Reads the flat row-major layout of DESIGN.md (9 x 2K scalars).
    pub fn from_flat(flat: &[T]) -> Result<Self, crate::LengthError> {
        crate::LengthError::check("dual tensor", 18 * K, flat.len())?;
        let mut t = Self::zero();
        for (e, x) in t.0.iter_mut().flatten().enumerate() {
            *x = crate::hmd_from_flat(&flat[e * 2 * K..(e + 1) * 2 * K]);
        }
        Ok(t)
    }
}
