//! The closed-form inverse (Algorithm 1 of the paper) written as a Rust user would write
//! it with the `num-dual` crate: plain `[D; 3]` vectors and `[[D; 3]; 3]` matrices of
//! `num_dual` numbers, `sin_cos`, `sqrt`, `atan2` from `DualNum`.
//!
//! An HMD number of order n is `Dual<T>` (the outer dual unit is eps0) over a number `T`
//! that carries the time derivatives up to order n:
//!
//! | order | `T` |
//! |---|---|
//! | 0 | `f64` |
//! | 1 | `Dual64` |
//! | 2 | `Dual2_64` |
//! | 3 | `Dual3_64` |
//! | 4 | `Dual2<Dual2_64>` (nested, both seeded with t, as num-dual's docs show) |
//! | 6 | `Dual3<Dual3_64>` |
//! | 8 | `Dual3<Dual3<Dual2_64>>` |
//!
//! num-dual has no scalar type of order above 3; orders 4, 6, 8 use the documented
//! nesting (`f(t + e1 + e2)`: the slot `(i, j)` holds the derivative of order `i + j`).
//! num-dual stores derivatives, not Taylor coefficients; [`TimeSeries`] converts.

use num_dual::{Dual, Dual2, Dual3, DualNum};

/// A num-dual number carrying time derivatives `0..=ORDER` of one scalar.
pub trait TimeSeries: DualNum<Primitive = f64> + Copy {
    /// Highest derivative carried.
    const ORDER: usize;
    /// From derivatives `d[0..=ORDER]`.
    fn from_derivatives(d: &[f64]) -> Self;
    /// The derivative of order `n <= ORDER`.
    fn derivative(&self, n: usize) -> f64;
}

impl TimeSeries for f64 {
    const ORDER: usize = 0;
    fn from_derivatives(d: &[f64]) -> Self {
        d[0]
    }
    fn derivative(&self, n: usize) -> f64 {
        debug_assert_eq!(n, 0);
        *self
    }
}

impl<T: TimeSeries> TimeSeries for Dual<T> {
    const ORDER: usize = 1 + T::ORDER;
    fn from_derivatives(d: &[f64]) -> Self {
        Dual::new(T::from_derivatives(d), T::from_derivatives(&d[1..]))
    }
    fn derivative(&self, n: usize) -> f64 {
        match n {
            0 => self.re.derivative(0),
            _ => self.eps.derivative(n - 1),
        }
    }
}

impl<T: TimeSeries> TimeSeries for Dual2<T> {
    const ORDER: usize = 2 + T::ORDER;
    fn from_derivatives(d: &[f64]) -> Self {
        Dual2::new(
            T::from_derivatives(d),
            T::from_derivatives(&d[1..]),
            T::from_derivatives(&d[2..]),
        )
    }
    fn derivative(&self, n: usize) -> f64 {
        match n {
            0 => self.re.derivative(0),
            1 => self.v1.derivative(0),
            _ => self.v2.derivative(n - 2),
        }
    }
}

impl<T: TimeSeries> TimeSeries for Dual3<T> {
    const ORDER: usize = 3 + T::ORDER;
    fn from_derivatives(d: &[f64]) -> Self {
        Dual3::new(
            T::from_derivatives(d),
            T::from_derivatives(&d[1..]),
            T::from_derivatives(&d[2..]),
            T::from_derivatives(&d[3..]),
        )
    }
    fn derivative(&self, n: usize) -> f64 {
        match n {
            0 => self.re.derivative(0),
            1 => self.v1.derivative(0),
            2 => self.v2.derivative(0),
            _ => self.v3.derivative(n - 3),
        }
    }
}

/// Order 0: dual numbers.
pub type Nd0 = Dual<f64>;
/// Order 1.
pub type Nd1 = Dual<num_dual::Dual64>;
/// Order 2.
pub type Nd2 = Dual<num_dual::Dual2_64>;
/// Order 3: a dual number over third-order dual numbers.
pub type Nd3 = Dual<num_dual::Dual3_64>;
/// Order 4 (nested).
pub type Nd4 = Dual<Dual2<num_dual::Dual2_64>>;
/// Order 6 (nested).
pub type Nd6 = Dual<Dual3<num_dual::Dual3_64>>;
/// Order 8 (nested).
pub type Nd8 = Dual<Dual3<Dual3<num_dual::Dual2_64>>>;

/// A dual vector.
pub type Vec3<D> = [D; 3];
/// A dual tensor, row major.
pub type Mat3<D> = [[D; 3]; 3];

fn dot<D: DualNum + Copy>(a: &Vec3<D>, b: &Vec3<D>) -> D {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross<D: DualNum + Copy>(a: &Vec3<D>, b: &Vec3<D>) -> Vec3<D> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn mat_vec<D: DualNum + Copy>(m: &Mat3<D>, v: &Vec3<D>) -> Vec3<D> {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn transpose<D: DualNum + Copy>(m: &Mat3<D>) -> Mat3<D> {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[j][i]))
}

/// Rodrigues' formula for the screw about line `u` by the dual angle `angle` (Eq. 31):
/// `I + sin(angle) (u x) + (1 - cos(angle)) (u x)^2`.
fn screw<D: DualNum + Copy>(u: &Vec3<D>, angle: D) -> Mat3<D> {
    let zero = D::zero();
    let k = [
        [zero, -u[2], u[1]],
        [u[2], zero, -u[0]],
        [-u[1], u[0], zero],
    ];
    let k2 = [0, 1, 2]
        .map(|i| [0, 1, 2].map(|j| k[i][0] * k[0][j] + k[i][1] * k[1][j] + k[i][2] * k[2][j]));
    let (s, c) = angle.sin_cos();
    let v = D::one() - c;
    [0, 1, 2].map(|i| {
        [0, 1, 2].map(|j| {
            let e = s * k[i][j] + v * k2[i][j];
            if i == j {
                e + D::one()
            } else {
                e
            }
        })
    })
}

/// A line `direction + eps0 moment` as a num-dual dual vector.
pub fn line<T: TimeSeries>(direction: [f64; 3], moment: [f64; 3]) -> Vec3<Dual<T>> {
    [0, 1, 2].map(|i| Dual::new(T::from(direction[i]), T::from(moment[i])))
}

/// The target tensor in num-dual numbers from the runtime's Taylor coefficients
/// (`re[k]`, `du[k]`: k-th derivative / k!).
pub fn target<T: TimeSeries, const K: usize>(t: &hmd_runtime::DualTensor<f64, K>) -> Mat3<Dual<T>> {
    assert_eq!(T::ORDER + 1, K, "num-dual type and target order differ");
    let conv = |c: &[f64; K]| {
        let mut f = 1.0;
        let d: [f64; K] = core::array::from_fn(|k| {
            if k > 0 {
                f *= k as f64;
            }
            c[k] * f
        });
        T::from_derivatives(&d)
    };
    t.0.map(|row| row.map(|h| Dual::new(conv(&h.re.c), conv(&h.du.c))))
}

/// The joints as the runtime's Taylor coefficients, flat (2 branches x 3 joints x 2K).
pub fn joints_flat<T: TimeSeries>(j: &[[Dual<T>; 3]; 2]) -> Vec<f64> {
    let k = T::ORDER + 1;
    let mut out = Vec::with_capacity(12 * k);
    for h in j.iter().flatten() {
        for part in [&h.re, &h.eps] {
            let mut f = 1.0;
            for n in 0..k {
                if n > 0 {
                    f *= n as f64;
                }
                out.push(part.derivative(n) / f);
            }
        }
    }
    out
}

/// The tolerances of the runtime's status bits (DESIGN.md), so both compute the same words.
const TOL: f64 = 1e-12;

/// Algorithm 1: both branches and their status bits, for the chain `lines` and the target
/// `r` (the HMD tensor). `lines` are the three joint lines as num-dual dual vectors.
pub fn inverse<T: TimeSeries>(
    lines: &[Vec3<Dual<T>>; 3],
    r: &Mat3<Dual<T>>,
) -> ([[Dual<T>; 3]; 2], [u32; 2]) {
    let [u1, u2, u3] = lines;
    let a = dot(&cross(u2, u1), &cross(u2, u3)); // (25)
    let b = dot(u1, &cross(u2, u3)); // (26)
    let k = dot(u1, u2) * dot(u2, u3);
    let w1 = mat_vec(r, u3); // (33)
    let w3 = mat_vec(&transpose(r), u1); // (36)
    let c = dot(u1, &w1) - k; // (27)
    let rr = a * a + b * b;
    let d2 = rr - c * c;
    let d = d2.sqrt(); // (29)

    // Status bits on real parts (DESIGN.md).
    let re = |x: &Dual<T>| x.re.derivative(0);
    let (cr, rr0, d20) = (re(&c), re(&rr), re(&d2));
    let mut shared = 0u32;
    if cr * cr <= rr0 + rr0 * TOL {
        shared |= 1;
    }
    if rr0 * TOL < d20 {
        shared |= 2;
    }
    let x = cross(&u1.map(|v| re(&v)), &w1.map(|v| re(&v)));
    if TOL < x[0] * x[0] + x[1] * x[1] + x[2] * x[2] {
        shared |= 4;
    }

    let u1xw1 = cross(u1, &w1);
    let u3xw3 = cross(u3, &w3);
    let branch = |y: Dual<T>, x: Dual<T>| {
        let alpha2 = y.atan2(x); // (28)
        let r2 = screw(u2, alpha2); // (31)
        let v1 = mat_vec(&r2, u3); // (32)
        let alpha1 = dot(u1, &cross(&v1, &w1)).atan2(dot(&cross(u1, &v1), &u1xw1)); // (34)
        let v3 = mat_vec(&transpose(&r2), u1); // (35)
        let alpha3 = dot(u3, &cross(&w3, &v3)).atan2(dot(&cross(u3, &v3), &u3xw3)); // (37)
        let joints = [alpha1, alpha2, alpha3];
        let finite = joints.iter().all(|j| {
            (0..=T::ORDER)
                .all(|n| j.re.derivative(n).is_finite() && j.eps.derivative(n).is_finite())
        });
        (joints, shared | if finite { 8 } else { 0 })
    };
    let (j0, s0) = branch(b * c + a * d, a * c - b * d);
    let (j1, s1) = branch(b * c - a * d, a * c + b * d);
    ([j0, j1], [s0, s1])
}
