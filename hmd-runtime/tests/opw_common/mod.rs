//! Shared by the OPW tests: the published arms, the paper's forward map and the
//! geometric branch slot written independently of the crate, random jets, errors.
#![allow(dead_code)]

use crate::common::{angle_diff, Rng};
use core::f64::consts::{FRAC_PI_2, PI};
use hmd_runtime::{DualTensor, Hmd, OpwArm, OpwParameters};
#[derive(Clone, Copy)]
pub struct Published {
    pub name: &'static str,
    pub p: OpwParameters<f64>,
    pub offsets: [f64; 6],
    pub signs: [i8; 6],
}

pub fn published() -> [Published; 4] {
    let p = |a1, a2, b, c1, c2, c3, c4| OpwParameters {
        a1,
        a2,
        b,
        c1,
        c2,
        c3,
        c4,
    };
    [
        Published {
            name: "KUKA KR6 R700 sixx",
            p: p(0.025, -0.035, 0.0, 0.400, 0.315, 0.365, 0.080),
            offsets: [0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
            signs: [-1, 1, 1, -1, 1, -1],
        },
        Published {
            name: "ABB IRB 2400/10",
            p: p(0.100, -0.135, 0.0, 0.615, 0.705, 0.755, 0.085),
            offsets: [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0],
            signs: [1; 6],
        },
        Published {
            name: "Fanuc R-2000iB/200R",
            p: p(0.720, -0.225, 0.0, 0.600, 1.075, 1.280, 0.235),
            offsets: [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0],
            signs: [1; 6],
        },
        Published {
            name: "Staubli TX40",
            p: p(0.0, 0.0, 0.035, 0.320, 0.225, 0.225, 0.065),
            offsets: [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0],
            signs: [1; 6],
        },
    ]
}

pub fn arm(r: &Published) -> OpwArm<f64> {
    OpwArm::new(r.p, r.offsets, r.signs).unwrap()
}

// ---------------------------------------------------------------------------------------
// The paper's forward map in plain f64, written here independently of the crate.

pub type M3 = [[f64; 3]; 3];

pub fn mat_mul(a: &M3, b: &M3) -> M3 {
    core::array::from_fn(|i| core::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

pub fn rot_z(q: f64) -> M3 {
    let (s, c) = q.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

pub fn rot_y(q: f64) -> M3 {
    let (s, c) = q.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

/// Model angles `q = sign * joint - offset`.
pub fn model(r: &Published, joints: &[f64; 6]) -> [f64; 6] {
    core::array::from_fn(|i| f64::from(r.signs[i]) * joints[i] - r.offsets[i])
}

/// Joint values from model angles.
pub fn joints_of(r: &Published, q: &[f64; 6]) -> [f64; 6] {
    core::array::from_fn(|i| f64::from(r.signs[i]) * (q[i] + r.offsets[i]))
}

/// The flange pose of the paper's forward kinematics: wrist centre
/// `Rz(q1) (c2 sin q2 + k sin(q2 + q3 + psi3) + a1, b, c2 cos q2 + k cos(..)) + c1 z`,
/// `R = Rz(q1) Ry(q2 + q3) Rz(q4) Ry(q5) Rz(q6)`, flange = wrist centre + c4 R z.
pub fn paper_fk(r: &Published, joints: &[f64; 6]) -> (M3, [f64; 3]) {
    let q = model(r, joints);
    let p = &r.p;
    let psi3 = p.a2.atan2(p.c3);
    let k = p.a2.hypot(p.c3);
    let cx1 = p.c2 * q[1].sin() + k * (q[1] + q[2] + psi3).sin() + p.a1;
    let cz1 = p.c2 * q[1].cos() + k * (q[1] + q[2] + psi3).cos();
    let (s1, c1) = q[0].sin_cos();
    let c = [cx1 * c1 - p.b * s1, cx1 * s1 + p.b * c1, cz1 + p.c1];
    let rot = [
        rot_z(q[0]),
        rot_y(q[1] + q[2]),
        rot_z(q[3]),
        rot_y(q[4]),
        rot_z(q[5]),
    ]
    .iter()
    .fold(rot_z(0.0), |acc, m| mat_mul(&acc, m));
    let pos = core::array::from_fn(|i| c[i] + p.c4 * rot[i][2]);
    (rot, pos)
}

/// The branch slot of model angles, from the geometry (module documentation of `opw`):
/// shoulder front when the wrist centre is on the `+x` side of joint 1 in the arm's frame;
/// elbow up when, seen with the wrist centre to the right of joint 1, joint 3 is to the
/// left of the line joint 2 -> wrist centre; wrist flip when `sin q5 < 0`.
pub fn expected_slot(r: &Published, q: &[f64; 6]) -> usize {
    let p = &r.p;
    let psi3 = p.a2.atan2(p.c3);
    let k = p.a2.hypot(p.c3);
    // Arm plane coordinates (x along the arm's frame after q1, z up).
    let p2 = [p.a1, p.c1];
    let p3 = [p.a1 + p.c2 * q[1].sin(), p.c1 + p.c2 * q[1].cos()];
    let wc = [
        p3[0] + k * (q[1] + q[2] + psi3).sin(),
        p3[1] + k * (q[1] + q[2] + psi3).cos(),
    ];
    let back = wc[0] < 0.0;
    let f = if back { -1.0 } else { 1.0 };
    let (d, e) = (
        [wc[0] - p2[0], wc[1] - p2[1]],
        [p3[0] - p2[0], p3[1] - p2[1]],
    );
    let left = f * (d[0] * e[1] - d[1] * e[0]) > 0.0;
    // Where the wrist centre is farther out than joint 2, "left" is "above the line".
    if f * d[0] > 1e-3 {
        let above = e[1] - d[1] * e[0] / d[0] > 0.0;
        assert_eq!(left, above, "elbow side: {q:?}");
    }
    let flip = q[4].sin() < 0.0;
    4 * usize::from(back) + 2 * usize::from(!left) + usize::from(flip)
}

// ---------------------------------------------------------------------------------------
// Jets.

/// Random model-angle jets: angles in (-pi, pi), other coefficients in [-s, s].
pub fn random_model<const K: usize>(rng: &mut Rng, s: f64) -> [[f64; K]; 6] {
    core::array::from_fn(|_| {
        let mut c: [f64; K] = core::array::from_fn(|_| rng.uniform(-s, s));
        c[0] = rng.uniform(-PI, PI);
        c
    })
}

/// Random model-angle jets (as [`random_model`], s = 0.5) pushed towards a singularity
/// of `kind`: 0 the wrist (q5), 1 the elbow (q3 + psi3), 2 the shoulder (the wrist
/// centre over the joint-1 axis), at distance 10^-u (relative to the reach for the
/// shoulder), u uniform in [0, 7], either side. `None` where the shoulder case has no
/// elbow angle for the drawn q2 (draw again).
pub fn near_singular_model<const K: usize>(
    rng: &mut Rng,
    r: &Published,
    kind: usize,
) -> Option<[[f64; K]; 6]> {
    let p = r.p;
    let (psi3, k) = (p.a2.atan2(p.c3), p.a2.hypot(p.c3));
    let reach = p.a1.abs() + p.c2 + k;
    let mut q = random_model::<K>(rng, 0.5);
    let d = 10f64.powf(-rng.uniform(0.0, 7.0)) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
    match kind {
        0 => q[4][0] = d,
        1 => q[2][0] = d - psi3,
        _ => {
            let s = (d.abs() * reach - p.a1 - p.c2 * q[1][0].sin()) / k;
            if s.abs() > 1.0 {
                return None;
            }
            q[2][0] = if rng.unit() < 0.5 {
                s.asin()
            } else {
                PI - s.asin()
            } - q[1][0]
                - psi3;
        }
    }
    Some(q)
}

/// `f(arm, its robot, kind, q)` for `cases` jets of [`near_singular_model`] per published
/// arm, the kinds in turn (wrist, elbow, shoulder), all from one generator seeded `seed`.
pub fn near_singular_cases<const K: usize>(
    cases: usize,
    seed: u64,
    mut f: impl FnMut(&OpwArm<f64>, &Published, usize, [[f64; K]; 6]),
) {
    let mut rng = Rng::new(seed);
    for r in published() {
        let arm = arm(&r);
        let mut done = 0;
        while done < cases {
            let kind = done % 3;
            let Some(q) = near_singular_model::<K>(&mut rng, &r, kind) else {
                continue;
            };
            done += 1;
            f(&arm, &r, kind, q);
        }
    }
}

/// A sweep's case count from the environment variable `var`, else `default`.
pub fn cases_from_env(var: &str, default: usize) -> usize {
    std::env::var(var)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// Joint hyper-states from model-angle jets (du = 0).
pub fn joint_jets<const K: usize>(r: &Published, q: &[[f64; K]; 6]) -> [Hmd<f64, K>; 6] {
    core::array::from_fn(|i| {
        let s = f64::from(r.signs[i]);
        let mut re = q[i].map(|x| s * x);
        re[0] = s * (q[i][0] + r.offsets[i]);
        Hmd::from_coefficients(re, [0.0; K])
    })
}

/// Relative error of recovered joints against the truth: angles modulo 2 pi, the other
/// coefficients directly, each relative to max(1, |truth|); du must be exactly 0.
pub fn joint_error<const K: usize>(got: &[Hmd<f64, K>; 6], truth: &[Hmd<f64, K>; 6]) -> f64 {
    let mut worst = 0.0f64;
    for (g, t) in got.iter().zip(truth) {
        for k in 0..K {
            let e = if k == 0 {
                angle_diff(g.re.c[0], t.re.c[0])
            } else {
                (g.re.c[k] - t.re.c[k]) / t.re.c[k].abs().max(1.0)
            };
            if !e.is_finite() || g.du.c[k] != 0.0 {
                return f64::INFINITY;
            }
            worst = worst.max(e.abs());
        }
    }
    worst
}

pub fn tensor_scale<const K: usize>(t: &DualTensor<f64, K>) -> f64 {
    t.0.iter()
        .flatten()
        .flat_map(|x| x.re.c.iter().chain(x.du.c.iter()))
        .fold(1.0f64, |m, v| m.max(v.abs()))
}
