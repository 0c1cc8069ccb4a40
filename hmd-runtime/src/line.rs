//! Lines (unit dual vectors) and screw exponentials.

use crate::{DualTensor, DualVector, Hmd, Real};
use core::fmt;

/// A line of space as a unit dual vector `direction + eps0 moment`, `|direction| = 1`,
/// `direction . moment = 0`, `moment = p x direction` for any point `p` on the line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line<T> {
    direction: [T; 3],
    moment: [T; 3],
}

/// How far from orthogonal a direction and a moment may be, relative to `|moment|`.
pub const LINE_ORTHOGONALITY_TOL: f64 = 1e-9;

/// What is wrong with the data given for a line.
#[derive(Clone, Debug, PartialEq)]
pub enum LineError {
    /// The direction has zero (or non-finite, or below 1e-12) length.
    ZeroDirection {
        /// The length found.
        length: f64,
    },
    /// The moment is not orthogonal to the direction.
    NotOrthogonal {
        /// `direction . moment` after normalizing the direction.
        dot: f64,
        /// The tolerance it exceeded.
        tolerance: f64,
    },
    /// A coordinate is NaN or infinite.
    NotFinite {
        /// Which quantity (`"direction"`, `"moment"` or `"point"`).
        quantity: &'static str,
    },
}

impl fmt::Display for LineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LineError::ZeroDirection { length } => {
                write!(f, "direction has zero length (|direction| = {length:e})")
            }
            LineError::NotOrthogonal { dot, tolerance } => write!(
                f,
                "moment is not orthogonal to direction: direction . moment = {dot} \
                 (tolerance {tolerance:e}); a line's moment is p x direction for a point p on it"
            ),
            LineError::NotFinite { quantity } => write!(f, "{quantity} is not finite"),
        }
    }
}

impl core::error::Error for LineError {}

/// Euclidean length, scaled so that huge (or tiny) finite coordinates do not overflow.
fn norm(v: [f64; 3]) -> f64 {
    let s = v[0].abs().max(v[1].abs()).max(v[2].abs());
    if s == 0.0 || !s.is_finite() {
        return s;
    }
    let w = v.map(|x| x / s);
    s * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl Line<f64> {
    /// A line from its direction and moment.
    ///
    /// A direction that is not unit is normalized and the moment divided by the same
    /// length, so `moment = p x direction` may be given for the direction as given.
    pub fn new(direction: [f64; 3], moment: [f64; 3]) -> Result<Self, LineError> {
        if direction.iter().any(|x| !x.is_finite()) {
            return Err(LineError::NotFinite {
                quantity: "direction",
            });
        }
        if moment.iter().any(|x| !x.is_finite()) {
            return Err(LineError::NotFinite { quantity: "moment" });
        }
        let len = norm(direction);
        if len < 1e-12 {
            return Err(LineError::ZeroDirection { length: len });
        }
        let u = direction.map(|x| x / len);
        let m = moment.map(|x| x / len);
        let dot = u[0] * m[0] + u[1] * m[1] + u[2] * m[2];
        let tolerance = LINE_ORTHOGONALITY_TOL * norm(m).max(1.0);
        if dot.abs() > tolerance {
            return Err(LineError::NotOrthogonal { dot, tolerance });
        }
        Ok(Line {
            direction: u,
            moment: m,
        })
    }

    /// A line through `point` along `direction` (normalized); moment `point x direction`.
    pub fn through_point(direction: [f64; 3], point: [f64; 3]) -> Result<Self, LineError> {
        if point.iter().any(|x| !x.is_finite()) {
            return Err(LineError::NotFinite { quantity: "point" });
        }
        Line::new(direction, cross(point, direction))
    }

    /// The point of the line closest to the origin, `direction x moment`.
    pub fn closest_point(&self) -> [f64; 3] {
        cross(self.direction, self.moment)
    }
}

impl<T: Real> Line<T> {
    /// A line from raw parts, without validation (for pre-validated or symbolic data).
    pub fn new_unchecked(direction: [T; 3], moment: [T; 3]) -> Self {
        Line { direction, moment }
    }

    /// Unit direction.
    pub fn direction(&self) -> [T; 3] {
        self.direction
    }

    /// Moment about the origin.
    pub fn moment(&self) -> [T; 3] {
        self.moment
    }

    /// The line as a constant dual vector of order `K - 1`.
    pub fn to_vector<const K: usize>(&self) -> DualVector<T, K> {
        DualVector::from_dual(self.direction, self.moment)
    }

    /// `line . v`, Theta(K) (the line's coefficients are constants).
    pub fn dot<const K: usize>(&self, v: &DualVector<T, K>) -> Hmd<T, K> {
        v.0[0].mul_dual(self.direction[0], self.moment[0])
            + v.0[1].mul_dual(self.direction[1], self.moment[1])
            + v.0[2].mul_dual(self.direction[2], self.moment[2])
    }

    /// `line x v`, Theta(K).
    pub fn cross<const K: usize>(&self, v: &DualVector<T, K>) -> DualVector<T, K> {
        let (u, m) = (self.direction, self.moment);
        let d = |i: usize, x: &Hmd<T, K>| x.mul_dual(u[i], m[i]);
        let v = &v.0;
        DualVector([
            d(1, &v[2]) - d(2, &v[1]),
            d(2, &v[0]) - d(0, &v[2]),
            d(0, &v[1]) - d(1, &v[0]),
        ])
    }

    /// `T v` for a tensor applied to this (constant) line, Theta(K) per entry.
    pub fn image<const K: usize>(&self, t: &DualTensor<T, K>) -> DualVector<T, K> {
        let (u, m) = (self.direction, self.moment);
        DualVector([0, 1, 2].map(|i| {
            t.0[i][0].mul_dual(u[0], m[0])
                + t.0[i][1].mul_dual(u[1], m[1])
                + t.0[i][2].mul_dual(u[2], m[2])
        }))
    }

    /// The screw exponential `exp(angle (u x)) = I + sin(angle) (u x) + (1 - cos(angle)) (u x)^2`
    /// (Rodrigues' formula in HMD arithmetic, Eq. 17, 31): an orthogonal dual tensor.
    pub fn screw<const K: usize>(&self, angle: &Hmd<T, K>) -> DualTensor<T, K> {
        // (u x) and (u x)^2 as dual constants, computed in order-0 HMD arithmetic.
        let s1 = self.to_vector::<1>().skew();
        let s2 = s1.mul_tensor(&s1);
        let (sin, cos) = angle.sin_cos();
        let vers = Hmd::one() - cos;
        DualTensor([0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let a = s1.0[i][j];
                let b = s2.0[i][j];
                let mut e =
                    sin.mul_dual(a.re.c[0], a.du.c[0]) + vers.mul_dual(b.re.c[0], b.du.c[0]);
                if i == j {
                    e.re.c[0] += T::one();
                }
                e
            })
        }))
    }
}
