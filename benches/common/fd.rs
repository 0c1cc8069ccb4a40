//! Finite differences, what users do today: the order-0 closed-form inverse at `2m + 1`
//! time samples of the target trajectory and central differences for the derivatives.

use hmd_runtime::{DualTensor, Hmd};

/// The 12 joint values of one order-0 inverse: `[branch][joint][angle, translation]`.
pub type Sample = [[[f64; 2]; 3]; 2];

/// Derivative estimates `[branch][joint][angle, translation][derivative 1..=order]`.
pub type Estimate<const N: usize> = [[[[f64; N]; 2]; 3]; 2];

/// The order-0 targets at `t0 + i h`, `i = -m..=m`: the forward kinematics of the
/// joint trajectories sampled in time.
pub fn samples(id: super::fixtures::ChainId, t0: f64, h: f64, m: usize) -> Vec<DualTensor<f64, 1>> {
    let chain = super::fixtures::chain(id);
    (0..2 * m + 1)
        .map(|i| {
            let t = t0 + (i as f64 - m as f64) * h;
            chain.forward_tensor(&super::fixtures::joints_at::<1>(id, t))
        })
        .collect()
}

/// Reads the order-0 joints of both branches.
#[inline(always)]
pub fn sample_of(j: &[[Hmd<f64, 1>; 3]; 2]) -> Sample {
    core::array::from_fn(|b| core::array::from_fn(|i| [j[b][i].re.c[0], j[b][i].du.c[0]]))
}

/// Reads the order-0 joints of both branches from the flat output layout (2K = 2 per joint).
#[inline(always)]
pub fn sample_of_flat(j: &[f64; 12]) -> Sample {
    core::array::from_fn(|b| core::array::from_fn(|i| [j[(3 * b + i) * 2], j[(3 * b + i) * 2 + 1]]))
}

/// `x` wrapped to `(-pi, pi]`, so an angle difference does not jump by 2 pi.
#[inline(always)]
fn wrap(x: f64) -> f64 {
    x - core::f64::consts::TAU * (x / core::f64::consts::TAU).round()
}

/// Velocity and acceleration from 3 samples (m = 1, second-order accurate).
#[inline(always)]
pub fn central3(s: &[Sample; 3], h: f64) -> Estimate<2> {
    let (ih, ih2) = (1.0 / h, 1.0 / (h * h));
    core::array::from_fn(|b| {
        core::array::from_fn(|j| {
            core::array::from_fn(|q| {
                let f0 = s[1][b][j][q];
                let (dm, dp) = if q == 0 {
                    (wrap(s[0][b][j][q] - f0), wrap(s[2][b][j][q] - f0))
                } else {
                    (s[0][b][j][q] - f0, s[2][b][j][q] - f0)
                };
                [(dp - dm) * 0.5 * ih, (dp + dm) * ih2]
            })
        })
    })
}

/// Velocity, acceleration (fourth-order accurate) and jerk (second-order accurate) from
/// 5 samples (m = 2).
#[inline(always)]
pub fn central5(s: &[Sample; 5], h: f64) -> Estimate<3> {
    let (ih, ih2, ih3) = (1.0 / h, 1.0 / (h * h), 1.0 / (h * h * h));
    core::array::from_fn(|b| {
        core::array::from_fn(|j| {
            core::array::from_fn(|q| {
                let f0 = s[2][b][j][q];
                // Differences to the centre sample (angles wrapped).
                let g: [f64; 5] = core::array::from_fn(|i| {
                    let d = s[i][b][j][q] - f0;
                    if q == 0 {
                        wrap(d)
                    } else {
                        d
                    }
                });
                let v = (g[0] - 8.0 * g[1] + 8.0 * g[3] - g[4]) * (ih / 12.0);
                let a = (-g[0] + 16.0 * g[1] + 16.0 * g[3] - g[4]) * (ih2 / 12.0);
                let jk = (-g[0] + 2.0 * g[1] - 2.0 * g[3] + g[4]) * (0.5 * ih3);
                [v, a, jk]
            })
        })
    })
}
