//! Chains and valid targets for the benchmarks and their checks.
//!
//! Every target is the forward kinematics of fixed joint hyper-states, so it is a valid
//! (orthogonal, reachable) target by construction. The joint hyper-states are the Taylor
//! coefficients at `t = 0` of smooth sinusoidal joint trajectories, so the same data also
//! serves the finite-difference comparison (a trajectory sampled in time).

use hmd_runtime::{Chain3C, DualTensor, Hmd, Line};

/// Which chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChainId {
    /// The arm of the paper's example (Fig. 1), axis-aligned-ish lines.
    Paper,
    /// A chain with generic lines: no direction or moment component is zero.
    Generic,
}

impl ChainId {
    /// Both chains.
    pub const ALL: [ChainId; 2] = [ChainId::Paper, ChainId::Generic];

    /// Short name used in benchmark ids.
    pub fn name(self) -> &'static str {
        match self {
            ChainId::Paper => "paper",
            ChainId::Generic => "generic_lines",
        }
    }
}

/// Direction and moment of the three lines of a chain, base to tip.
pub fn axes(id: ChainId) -> [([f64; 3], [f64; 3]); 3] {
    match id {
        ChainId::Paper => {
            let p = hmd_test_kit::paper::example();
            core::array::from_fn(|i| (p.directions[i], p.moments[i]))
        }
        ChainId::Generic => {
            let dirs = [
                [0.62, -0.31, 0.72],
                [-0.27, 0.81, 0.52],
                [0.58, 0.44, -0.68],
            ];
            let points = [[0.10, -0.20, 0.30], [0.35, 0.12, 0.55], [-0.25, 0.40, 0.85]];
            core::array::from_fn(|i| {
                let l = Line::through_point(dirs[i], points[i]).expect("valid line");
                (l.direction(), l.moment())
            })
        }
    }
}

/// The chain as the runtime builds it (axis conditions checked).
pub fn chain(id: ChainId) -> Chain3C<f64> {
    let lines = axes(id).map(|(u, m)| Line::new(u, m).expect("unit line"));
    Chain3C::new(lines).expect("valid chain")
}

/// A joint trajectory `q(t) = base + amp sin(omega t + phase)` per joint quantity.
#[derive(Clone, Copy, Debug)]
pub struct Wave {
    /// Offset.
    pub base: f64,
    /// Amplitude.
    pub amp: f64,
    /// Angular frequency.
    pub omega: f64,
    /// Phase.
    pub phase: f64,
}

impl Wave {
    /// The k-th time derivative at `t`.
    pub fn derivative(&self, k: usize, t: f64) -> f64 {
        let arg = self.omega * t + self.phase + k as f64 * core::f64::consts::FRAC_PI_2;
        let v = self.amp * self.omega.powi(k as i32) * arg.sin();
        if k == 0 {
            self.base + v
        } else {
            v
        }
    }

    /// The Taylor coefficients at `t` (k-th derivative / k!).
    pub fn taylor<const K: usize>(&self, t: f64) -> [f64; K] {
        let mut f = 1.0;
        core::array::from_fn(|k| {
            if k > 0 {
                f *= k as f64;
            }
            self.derivative(k, t) / f
        })
    }
}

/// Joint trajectories of a chain: `[joint][0 = angle, 1 = translation]`.
pub fn waves(id: ChainId) -> [[Wave; 2]; 3] {
    let w = |base, amp, omega, phase| Wave {
        base,
        amp,
        omega,
        phase,
    };
    match id {
        ChainId::Paper => [
            [w(2.6, 0.4, 1.3, 0.3), w(-1.0, 0.5, 0.9, 1.1)],
            [w(-1.2, 0.3, 1.1, -0.7), w(0.5, 0.4, 1.4, 0.2)],
            [w(0.9, 0.5, 0.8, 2.0), w(0.3, 0.3, 1.2, -1.3)],
        ],
        ChainId::Generic => [
            [w(0.7, 0.35, 1.2, 0.9), w(0.2, 0.3, 1.0, -0.4)],
            [w(1.4, 0.3, 0.95, 0.1), w(-0.4, 0.25, 1.3, 0.8)],
            [w(-0.8, 0.4, 1.5, -1.2), w(0.6, 0.35, 0.7, 1.9)],
        ],
    }
}

/// The joint hyper-states at time `t` (Taylor coefficients of the trajectories).
pub fn joints_at<const K: usize>(id: ChainId, t: f64) -> [Hmd<f64, K>; 3] {
    waves(id).map(|[a, d]| Hmd::from_coefficients(a.taylor(t), d.taylor(t)))
}

/// The joint hyper-states at `t = 0`, the benchmark's fixed joints.
pub fn joints<const K: usize>(id: ChainId) -> [Hmd<f64, K>; 3] {
    joints_at(id, 0.0)
}

/// The benchmark target of order `K - 1`: forward kinematics of [`joints`].
pub fn target<const K: usize>(id: ChainId) -> DualTensor<f64, K> {
    chain(id).forward_tensor(&joints::<K>(id))
}

/// The flat layout of DESIGN.md: 9 entries x 2K, row major.
pub fn flat<const K: usize>(t: &DualTensor<f64, K>) -> Vec<f64> {
    let mut v = vec![0.0; 18 * K];
    t.to_flat(&mut v).expect("length 18 K");
    v
}

/// The generic kernel's joints in the flat output layout: 2 branches x 3 joints x 2K.
pub fn flat_joints<const K: usize>(j: &[[Hmd<f64, K>; 3]; 2]) -> Vec<f64> {
    let mut v = Vec::with_capacity(12 * K);
    for h in j.iter().flatten() {
        v.extend_from_slice(&h.re.c);
        v.extend_from_slice(&h.du.c);
    }
    v
}

/// Largest relative difference `|a - b| / max(1, |b|)` over two equally long slices.
pub fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "compared slices differ in length");
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let e = (x - y).abs() / y.abs().max(1.0);
            if e.is_nan() {
                f64::INFINITY
            } else {
                e
            }
        })
        .fold(0.0, f64::max)
}
