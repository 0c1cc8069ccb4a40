//! OPW arms (issue 12 benchmark): hmd-runtime's `OpwArm` inverse on the hyper-state
//! against what users of 6R industrial arms do today, in one criterion run, each with its
//! error printed beside it.
//!
//! The arm is the KUKA KR 6 R700 sixx with rs-opw-kinematics' published parameters (the
//! same numbers as examples/kuka_kr6_r700_sixx.toml). The targets come from analytic joint
//! trajectories `q_j(t) = q0_j + A_j sin(w_j t + phi_j)` at t = 0, so every joint
//! derivative is known exactly; 64 of them, drawn away from the singularities (the
//! followed slot of the order-3 solve is valid).
//!
//! Timed, per call (benchmark ids `opw/<implementation>`):
//!
//! - `hmd_generic_o0`, `hmd_generic_o3`: `OpwArm::<f64>::inverse_kernel::<K>` (all 8
//!   branches, status words, every Taylor coefficient: order 3 gives velocity,
//!   acceleration and jerk of every branch in one pass);
//! - `hmd_checked_o0`, `hmd_checked_o3`: `OpwArm::inverse` on a validated hyper-state:
//!   the same plus the forward kinematics of every branch and its residual (rs-opw's
//!   inverse also runs its FK on every solution, to keep only those that reach the pose);
//! - `rs_opw_o0`: rs-opw-kinematics' `OPWKinematics::inverse` (the pose, all solutions,
//!   each checked by its forward kinematics);
//! - `rs_opw_jacobian`: rs-opw's inverse, the solution nearest the reference branch, then
//!   rs-opw's `Jacobian::new` (forward differences of its FK, step 1e-6, as rs-opw uses it)
//!   and `velocities_from_vector` for the end-effector twist: velocity of one branch;
//! - `fd_rs_opw_m1`, `fd_rs_opw_m2`: 2m+1 rs-opw inverses along the trajectory (poses at
//!   t = 0, +-h (, +-2h) given: a user samples the path), the nearest solution each time,
//!   central differences: velocity and acceleration (m = 1, 3 solves) and jerk (m = 2, 5
//!   solves), one branch;
//! - `fd_hmd_m1`: the same with hmd's order-0 kernel (3 solves, all 8 branches).
//!
//! - `hmd_compiled_o0`, `hmd_compiled_o3`: the compiled kernels (`#[hmd_macros::opw]`, the
//!   code `hmd emit-rust` prints), all 8 branches with status.
//! - `hmd_tracked_generic_o3`, `hmd_tracked_compiled_o3`: the inverse with the running
//!   error bound (`OpwArm::inverse_tracked_raw`, and its compiled `ik_tracked_flat` from
//!   `#[opw(tracked = true)]`): the same with every coefficient's rounding bound and the
//!   status decided on it.
//!
//! - `opw_batch/<variant>/<order>`, orders 0 and 3, per target over n = 1024 targets
//!   sampled every 2 ms along one fixture's trajectory (what a path check does):
//!   `rust_single` (`ik_flat` n times), `rust_many` (`ik_many`: 8 lanes on AVX-512, 4 on
//!   AVX2 + FMA), `rust_many_w8`, `rust_many_w4`, `rust_many_loop` (the dispatch capped by
//!   `hmd_runtime::limit_x86_level` at each level this CPU runs), and `paired` (single and
//!   batch in turn inside every sample; a table on stderr gives their medians and the
//!   per-sample ratio single / batch); `opw_batch_par/<variant>/3`, n = 65536:
//!   `rust_many` against `rust_many_par` (all threads). The batch is checked against the
//!   single call first (status words identical, valid coefficients within 1e-10).
//!
//! Errors are computed once, before the timing, against the analytic derivatives, and
//! printed to stdout (criterion cannot print them): largest absolute error over the 64
//! targets of the followed branch, in rad, rad/s, rad/s^2, rad/s^3.
//!
//! Run: `cargo bench --bench opw -- --warm-up-time 1 --measurement-time 2`.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use hmd_runtime::nalgebra::Matrix4;
use hmd_runtime::{DualTensor, Hmd, HyperState, OpwArm, OpwParameters};
use rs_opw_kinematics::glam::DMat3;
use rs_opw_kinematics::jacobian::Jacobian;
use rs_opw_kinematics::kinematic_traits::{Joints, Kinematics, Pose};
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;
use std::f64::consts::TAU;
use std::time::{Duration, Instant};

mod common;

/// Number of targets.
const N: usize = 64;
/// rs-opw's Jacobian step (its documented use).
const JACOBIAN_STEP: f64 = 1e-6;
/// The timed finite-difference step (the errors are printed for several).
const FD_STEP: f64 = 1e-3;

/// Deterministic uniform numbers (splitmix64).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// An analytic joint trajectory `q0 + A sin(w t + phi)` per joint.
#[derive(Clone, Copy)]
struct Trajectory {
    q0: [f64; 6],
    amplitude: [f64; 6],
    omega: [f64; 6],
    phase: [f64; 6],
}

impl Trajectory {
    /// Derivative `k` of every joint at time `t`.
    fn derivative(&self, k: usize, t: f64) -> [f64; 6] {
        core::array::from_fn(|j| {
            let (a, w, x) = (
                self.amplitude[j],
                self.omega[j],
                self.omega[j] * t + self.phase[j],
            );
            let d = a
                * w.powi(k as i32)
                * match k % 4 {
                    0 => x.sin(),
                    1 => x.cos(),
                    2 => -x.sin(),
                    _ => -x.cos(),
                };
            if k == 0 {
                self.q0[j] + d
            } else {
                d
            }
        })
    }

    /// The joint jets at t = 0 (Taylor coefficients `q^(k) / k!`).
    fn jets<const K: usize>(&self) -> [Hmd<f64, K>; 6] {
        self.jets_at(0.0)
    }

    /// The joint jets at time `t`.
    fn jets_at<const K: usize>(&self, t: f64) -> [Hmd<f64, K>; 6] {
        let factorial = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
        let d: [[f64; 6]; K] = core::array::from_fn(|k| self.derivative(k, t));
        core::array::from_fn(|j| {
            Hmd::from_coefficients(core::array::from_fn(|k| d[k][j] / factorial(k)), [0.0; K])
        })
    }
}

/// One benchmark target with everything the implementations take as input.
struct Fixture {
    trajectory: Trajectory,
    /// The joints at t = 0 (the reference a user follows a branch by).
    q: [f64; 6],
    /// The followed hmd slot (the branch of the generating joints).
    slot: usize,
    /// Order 0 and order 3 targets (hmd), as tensors and as validated hyper-states.
    target0: DualTensor<f64, 1>,
    target3: DualTensor<f64, 4>,
    state0: HyperState<1>,
    state3: HyperState<4>,
    /// rs-opw poses at t = -2h, -h, 0, h, 2h.
    poses: [Pose; 5],
    /// hmd order-0 targets at the same times.
    targets0: [DualTensor<f64, 1>; 5],
    /// The end-effector twist at t = 0 (flange origin velocity, angular velocity, base
    /// frame), for rs-opw's Jacobian.
    twist: [f64; 6],
}

/// Angle `a - b` wrapped into [-pi, pi].
fn wrapped(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    if d > TAU / 2.0 {
        d - TAU
    } else {
        d
    }
}

fn distance(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| wrapped(*x, *y).abs())
        .fold(0.0, f64::max)
}

/// The rs-opw pose as a 4 x 4 matrix (the rotation matrix its inverse uses).
fn homogeneous(pose: &Pose) -> Matrix4<f64> {
    let r = DMat3::from_quat(pose.rotation);
    let t = pose.translation;
    let mut m = Matrix4::identity();
    for (j, col) in [r.x_axis, r.y_axis, r.z_axis].iter().enumerate() {
        m[(0, j)] = col.x;
        m[(1, j)] = col.y;
        m[(2, j)] = col.z;
    }
    m[(0, 3)] = t.x;
    m[(1, 3)] = t.y;
    m[(2, 3)] = t.z;
    m
}

fn arms() -> (OpwArm<f64>, OPWKinematics) {
    let p = Parameters::kuka_kr6_r700_sixx();
    let ours = OpwArm::new(
        OpwParameters {
            a1: p.a1,
            a2: p.a2,
            b: p.b,
            c1: p.c1,
            c2: p.c2,
            c3: p.c3,
            c4: p.c4,
        },
        p.offsets,
        p.sign_corrections,
    )
    .expect("published parameters");
    (ours, OPWKinematics::new(p))
}

fn fixtures(ours: &OpwArm<f64>, theirs: &OPWKinematics, h: f64) -> Vec<Fixture> {
    let mut rng = Rng(12);
    let mut out = Vec::with_capacity(N);
    while out.len() < N {
        let q0 = [
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, -0.6),
            rng.uniform(0.2, 1.4),
            rng.uniform(-2.0, 2.0),
            rng.uniform(0.5, 1.6),
            rng.uniform(-2.0, 2.0),
        ];
        let trajectory = Trajectory {
            q0,
            amplitude: core::array::from_fn(|_| rng.uniform(0.05, 0.3)),
            omega: core::array::from_fn(|_| rng.uniform(0.5, 2.0)),
            phase: core::array::from_fn(|_| rng.uniform(0.0, TAU)),
        };
        let Some(f) = fixture(ours, theirs, trajectory, h) else {
            continue;
        };
        out.push(f);
    }
    out
}

fn fixture(
    ours: &OpwArm<f64>,
    theirs: &OPWKinematics,
    trajectory: Trajectory,
    h: f64,
) -> Option<Fixture> {
    let state3 = ours.forward(&trajectory.jets::<4>());
    let q = trajectory.derivative(0, 0.0);
    let sol = ours.inverse(&state3);
    let slot = (0..8).min_by(|a, b| {
        let d = |s: usize| distance(&sol.branches[s].joints.map(|j| j.re.c[0]), &q);
        d(*a).total_cmp(&d(*b))
    })?;
    if !sol.branches[slot].status.is_valid() {
        return None;
    }
    let poses =
        [-2.0, -1.0, 0.0, 1.0, 2.0].map(|s| theirs.forward(&trajectory.derivative(0, s * h)));
    let targets0 = poses.map(|p| {
        *HyperState::<1>::from_homogeneous(&homogeneous(&p))
            .expect("a pose")
            .tensor()
    });
    let g = state3.pose_derivatives();
    let omega = g[1].fixed_view::<3, 3>(0, 0) * g[0].fixed_view::<3, 3>(0, 0).transpose();
    let twist = [
        g[1][(0, 3)],
        g[1][(1, 3)],
        g[1][(2, 3)],
        omega[(2, 1)],
        omega[(0, 2)],
        omega[(1, 0)],
    ];
    Some(Fixture {
        trajectory,
        q,
        slot,
        target0: targets0[2],
        target3: *state3.tensor(),
        state0: HyperState::from_tensor(targets0[2]).ok()?,
        state3,
        poses,
        targets0,
        twist,
    })
}

/// The rs-opw solution nearest `reference` (how a user follows one branch).
fn nearest(solutions: &[Joints], reference: &[f64; 6]) -> [f64; 6] {
    solutions
        .iter()
        .min_by(|a, b| distance(a, reference).total_cmp(&distance(b, reference)))
        .copied()
        .unwrap_or([f64::NAN; 6])
}

/// rs-opw's inverse and its Jacobian: the velocity of the branch nearest `reference`.
fn rs_opw_jacobian(theirs: &OPWKinematics, f: &Fixture, reference: &[f64; 6]) -> [f64; 6] {
    let q = nearest(&theirs.inverse(&f.poses[2]), reference);
    Jacobian::new(theirs, &q, JACOBIAN_STEP)
        .velocities_from_vector(&f.twist)
        .unwrap_or([f64::NAN; 6])
}

/// Joint values of 2m+1 rs-opw solves (the branch nearest `reference`): samples at
/// -mh..mh.
fn rs_opw_samples<const M: usize>(
    theirs: &OPWKinematics,
    f: &Fixture,
    reference: &[f64; 6],
) -> [[f64; 6]; 5] {
    let mut q = [[f64::NAN; 6]; 5];
    for (i, qi) in q.iter_mut().enumerate().skip(2 - M).take(2 * M + 1) {
        *qi = nearest(&theirs.inverse(&f.poses[i]), reference);
    }
    q
}

/// Central differences of samples at -2h..2h: (velocity, acceleration, jerk) with three
/// samples (m = 1: jerk NaN) or five (m = 2).
fn central<const M: usize>(q: &[[f64; 6]; 5], h: f64) -> [[f64; 6]; 3] {
    let d = |i: usize, j: usize, k: usize| wrapped(q[i][j], q[k][j]);
    let per_joint = |j: usize| {
        if M == 1 {
            [
                d(3, j, 1) / (2.0 * h),
                (d(3, j, 2) - d(2, j, 1)) / (h * h),
                f64::NAN,
            ]
        } else {
            [
                (8.0 * d(3, j, 1) - d(4, j, 0)) / (12.0 * h),
                (16.0 * (d(3, j, 2) - d(2, j, 1)) - (d(4, j, 2) - d(2, j, 0))) / (12.0 * h * h),
                (d(4, j, 0) - 2.0 * d(3, j, 1)) / (2.0 * h * h * h),
            ]
        }
    };
    let v: [[f64; 3]; 6] = core::array::from_fn(per_joint);
    core::array::from_fn(|k| core::array::from_fn(|j| v[j][k]))
}

/// hmd order-0 solves at -h, 0, h: every branch's samples (the followed slot's returned).
fn fd_hmd(ours: &OpwArm<f64>, f: &Fixture) -> [[f64; 6]; 5] {
    let mut q = [[f64::NAN; 6]; 5];
    for (i, qi) in q.iter_mut().enumerate().skip(1).take(3) {
        let (joints, _) = ours.inverse_kernel(&f.targets0[i]);
        *qi = joints[f.slot].map(|j| j.re.c[0]);
    }
    q
}

/// Largest |x - exact| over joints, or infinite when not finite.
fn err(x: &[f64; 6], exact: &[f64; 6], angles: bool) -> f64 {
    x.iter()
        .zip(exact)
        .map(|(a, b)| {
            let e = if angles { wrapped(*a, *b) } else { a - b }.abs();
            if e.is_nan() {
                f64::INFINITY
            } else {
                e
            }
        })
        .fold(0.0, f64::max)
}

/// Prints the errors of every implementation (once, before the timings).
fn print_errors(ours: &OpwArm<f64>, theirs: &OPWKinematics, fx: &[Fixture]) {
    // [position, velocity, acceleration, jerk]
    let mut rows: Vec<(String, [f64; 4])> = Vec::new();
    let mut add = |name: String, e: [f64; 4]| match rows.iter_mut().find(|r| r.0 == name) {
        Some(r) => {
            for (a, b) in r.1.iter_mut().zip(e) {
                *a = a.max(b);
            }
        }
        None => rows.push((name, e)),
    };
    let nan = f64::NAN;
    for f in fx {
        let exact: [[f64; 6]; 4] = core::array::from_fn(|k| f.trajectory.derivative(k, 0.0));
        let q0 = &exact[0];
        let (j0, _) = ours.inverse_kernel(&f.target0);
        add(
            "hmd_generic_o0".into(),
            [err(&j0[f.slot].map(|j| j.re.c[0]), q0, true), nan, nan, nan],
        );
        let (j3, _) = ours.inverse_kernel(&f.target3);
        let d: [[f64; 4]; 6] = j3[f.slot].map(|j| j.re.derivatives());
        let e3: [f64; 4] =
            core::array::from_fn(|k| err(&core::array::from_fn(|j| d[j][k]), &exact[k], k == 0));
        add("hmd_generic_o3".into(), e3);
        let rs = nearest(&theirs.inverse(&f.poses[2]), q0);
        add("rs_opw_o0".into(), [err(&rs, q0, true), nan, nan, nan]);
        let v = rs_opw_jacobian(theirs, f, q0);
        add(
            "rs_opw_jacobian".into(),
            [err(&rs, q0, true), err(&v, &exact[1], false), nan, nan],
        );
    }
    // Finite differences: the timed step and two others (fixtures rebuilt per step).
    for h in [1e-2, FD_STEP, 1e-4] {
        let fh = fixtures(ours, theirs, h);
        for f in &fh {
            let exact: [[f64; 6]; 4] = core::array::from_fn(|k| f.trajectory.derivative(k, 0.0));
            let q0 = &exact[0];
            let tag = if h == FD_STEP {
                String::new()
            } else {
                format!(" (h = {h:e})")
            };
            let c = central::<1>(&rs_opw_samples::<1>(theirs, f, q0), h);
            add(
                format!("fd_rs_opw_m1{tag}"),
                [
                    nan,
                    err(&c[0], &exact[1], false),
                    err(&c[1], &exact[2], false),
                    nan,
                ],
            );
            let c = central::<2>(&rs_opw_samples::<2>(theirs, f, q0), h);
            add(
                format!("fd_rs_opw_m2{tag}"),
                [
                    nan,
                    err(&c[0], &exact[1], false),
                    err(&c[1], &exact[2], false),
                    err(&c[2], &exact[3], false),
                ],
            );
            let c = central::<1>(&fd_hmd(ours, f), h);
            add(
                format!("fd_hmd_m1{tag}"),
                [
                    nan,
                    err(&c[0], &exact[1], false),
                    err(&c[1], &exact[2], false),
                    nan,
                ],
            );
        }
    }
    println!(
        "\nOPW benchmark errors: largest absolute error over {N} targets (KUKA KR 6 R700 sixx, \
         analytic joint trajectories), followed branch; h = {FD_STEP:e} is the timed step"
    );
    println!(
        "| implementation | position [rad] | velocity [rad/s] | acceleration [rad/s^2] | jerk [rad/s^3] |"
    );
    println!("|---|---|---|---|---|");
    let cell = |x: f64| {
        if x.is_nan() {
            "-".to_string()
        } else {
            format!("{x:.1e}")
        }
    };
    for (name, e) in &rows {
        println!(
            "| {name} | {} | {} | {} | {} |",
            cell(e[0]),
            cell(e[1]),
            cell(e[2]),
            cell(e[3])
        );
    }
    println!();
}

fn bench(c: &mut Criterion) {
    let (ours, theirs) = arms();
    let fx = fixtures(&ours, &theirs, FD_STEP);
    print_errors(&ours, &theirs, &fx);
    let mut g = c.benchmark_group("opw");
    let mut i = 0usize;
    let mut next = || {
        i = (i + 1) % N;
        &fx[i]
    };
    g.bench_function("hmd_generic_o0", |b| {
        b.iter(|| ours.inverse_kernel(black_box(&next().target0)))
    });
    g.bench_function("hmd_generic_o3", |b| {
        b.iter(|| ours.inverse_kernel(black_box(&next().target3)))
    });
    g.bench_function("hmd_checked_o0", |b| {
        b.iter(|| ours.inverse(black_box(&next().state0)))
    });
    g.bench_function("hmd_checked_o3", |b| {
        b.iter(|| ours.inverse(black_box(&next().state3)))
    });
    compiled_kernels(&mut g, &ours, &fx);
    g.bench_function("rs_opw_o0", |b| {
        b.iter(|| theirs.inverse(black_box(&next().poses[2])))
    });
    g.bench_function("rs_opw_jacobian", |b| {
        b.iter(|| {
            let f = next();
            rs_opw_jacobian(&theirs, black_box(f), &f.q)
        })
    });
    g.bench_function("fd_rs_opw_m1", |b| {
        b.iter(|| {
            let f = next();
            central::<1>(&rs_opw_samples::<1>(&theirs, black_box(f), &f.q), FD_STEP)
        })
    });
    g.bench_function("fd_rs_opw_m2", |b| {
        b.iter(|| {
            let f = next();
            central::<2>(&rs_opw_samples::<2>(&theirs, black_box(f), &f.q), FD_STEP)
        })
    });
    g.bench_function("fd_hmd_m1", |b| {
        b.iter(|| central::<1>(&fd_hmd(&ours, black_box(next())), FD_STEP))
    });
    g.finish();
}

// The compiled kernels of the KUKA KR6 R700 sixx: its published parameters (those of
// `Parameters::kuka_kr6_r700_sixx()`, checked against the runtime arm before timing).
#[hmd_macros::opw(
    order = 0,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0],
    sign_corrections = [-1, 1, 1, -1, 1, -1],
)]
struct Kr6O0;

#[hmd_macros::opw(
    order = 3,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0],
    sign_corrections = [-1, 1, 1, -1, 1, -1],
    tracked = true,
)]
struct Kr6O3;

/// A tensor in the kernels' target layout (row, column, re/du, coefficient).
fn flat<const K: usize, const L: usize>(t: &DualTensor<f64, K>) -> [f64; L] {
    let v: Vec<f64> =
        t.0.iter()
            .flatten()
            .flat_map(|d| d.re.c.into_iter().chain(d.du.c))
            .collect();
    v.try_into().expect("9 x 2K values")
}

/// `opw/hmd_compiled_o0` and `opw/hmd_compiled_o3`: the `#[hmd_macros::opw]` kernels'
/// `ik_flat` (all 8 branches with status), after checking that they equal the runtime's
/// `inverse_kernel` on every fixture (the same code traced, so to rounding); and
/// `opw/hmd_tracked_generic_o3`, `opw/hmd_tracked_compiled_o3`: the running-bound inverse,
/// runtime and compiled, checked the same way.
fn compiled_kernels(
    g: &mut criterion::BenchmarkGroup<criterion::measurement::WallTime>,
    ours: &OpwArm<f64>,
    fx: &[Fixture],
) {
    let t0: Vec<[f64; 18]> = fx.iter().map(|f| flat(&f.target0)).collect();
    let t3: Vec<[f64; 72]> = fx.iter().map(|f| flat(&f.target3)).collect();
    for (f, t) in fx.iter().zip(&t3) {
        let (mut j, mut s) = ([0.0; 192], [0u32; 8]);
        Kr6O3::ik_flat(t, &mut j, &mut s);
        let (rj, rs) = ours.inverse_kernel(&f.target3);
        assert_eq!(s, rs, "compiled order-3 status equals the runtime's");
        for (b, branch) in rj.iter().enumerate() {
            for (q, h) in branch.iter().enumerate() {
                for k in 0..4 {
                    let (x, y) = (j[(b * 6 + q) * 4 + k], h.re.c[k]);
                    assert!(
                        (x - y).abs() <= 1e-12 * y.abs().max(1.0) || rs[b] != 15,
                        "branch {b} joint {q} coefficient {k}: {x} vs {y}"
                    );
                }
            }
        }
    }
    for (f, t) in fx.iter().zip(&t3) {
        let (mut j, mut s, mut e) = ([0.0; 192], [0u32; 8], [0.0; 8]);
        Kr6O3::ik_tracked_flat(t, &mut j, &mut s, &mut e);
        let (raw, bounds) = ours.inverse_tracked_raw(&f.target3);
        assert_eq!(
            s,
            raw.status_bits(),
            "compiled tracked status equals the runtime's"
        );
        for (x, y) in e.iter().zip(&bounds) {
            assert!(
                x == y || (x - y).abs() <= 1e-9 * y.abs(),
                "bound {x} vs {y}"
            );
        }
    }
    let mut i = 0usize;
    let (mut j0, mut j3, mut s, mut e) = ([0.0; 48], [0.0; 192], [0u32; 8], [0.0; 8]);
    g.bench_function("hmd_compiled_o0", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            Kr6O0::ik_flat(black_box(&t0[i]), &mut j0, &mut s)
        })
    });
    g.bench_function("hmd_compiled_o3", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            Kr6O3::ik_flat(black_box(&t3[i]), &mut j3, &mut s)
        })
    });
    g.bench_function("hmd_tracked_generic_o3", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            ours.inverse_tracked_raw(black_box(&fx[i].target3))
        })
    });
    g.bench_function("hmd_tracked_compiled_o3", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            Kr6O3::ik_tracked_flat(black_box(&t3[i]), &mut j3, &mut s, &mut e)
        })
    });
}

/// Targets per batch, and of the parallel comparison.
const N_BATCH: usize = 1024;
const N_PAR: usize = 65536;

/// `n` targets (the kernels' flat layout) every 2 ms along the first fixture's trajectory.
fn path_targets<const K: usize, const L: usize>(
    ours: &OpwArm<f64>,
    trajectory: &Trajectory,
    n: usize,
) -> Vec<[f64; L]> {
    (0..n)
        .map(|i| {
            flat(
                ours.forward(&trajectory.jets_at::<K>(i as f64 * 2e-3))
                    .tensor(),
            )
        })
        .collect()
}

/// The `opw_batch` and `opw_batch_par` groups (see the file's documentation).
fn batch(c: &mut Criterion) {
    let (ours, theirs) = arms();
    let trajectory = fixtures(&ours, &theirs, FD_STEP)[0].trajectory;
    let mut g = c.benchmark_group("opw_batch");
    g.throughput(criterion::Throughput::Elements(N_BATCH as u64));
    let mut table = Vec::new();
    macro_rules! order {
        ($r:ident, $k:literal) => {{
            let order = $k - 1;
            let ts: Vec<[f64; 18 * $k]> =
                path_targets::<$k, { 18 * $k }>(&ours, &trajectory, N_BATCH);
            let mut joints = vec![[0.0f64; 48 * $k]; N_BATCH];
            let mut status = vec![[0u32; 8]; N_BATCH];
            let (mut bj, mut bs) = (joints.clone(), status.clone());
            for ((t, j), s) in ts.iter().zip(&mut joints).zip(&mut status) {
                $r::ik_flat(t, j, s);
            }
            $r::ik_many(&ts, &mut bj, &mut bs).unwrap();
            for i in 0..N_BATCH {
                hmd_test_kit::assert_batch_item(
                    (&joints[i], &status[i]),
                    (&bj[i], &bs[i]),
                    15,
                    1e-10,
                    &format!("order {order} target {i}"),
                );
            }
            let valid = status.iter().flatten().filter(|&&w| w == 15).count();
            assert!(valid >= N_BATCH, "order {order}: only {valid} valid slots");
            g.bench_function(BenchmarkId::new("rust_single", order), |b| {
                b.iter(|| {
                    for ((t, j), s) in black_box(&ts).iter().zip(&mut joints).zip(&mut status) {
                        $r::ik_flat(t, j, s);
                    }
                })
            });
            g.bench_function(BenchmarkId::new("rust_many", order), |b| {
                b.iter(|| $r::ik_many(black_box(&ts), &mut joints, &mut status).unwrap())
            });
            let cpu = hmd_runtime::x86_level();
            for (variant, level) in [
                ("rust_many_w8", 4u8),
                ("rust_many_w4", 3),
                ("rust_many_loop", 0),
            ] {
                if cpu >= level {
                    hmd_runtime::limit_x86_level(level);
                    g.bench_function(BenchmarkId::new(variant, order), |b| {
                        b.iter(|| $r::ik_many(black_box(&ts), &mut joints, &mut status).unwrap())
                    });
                }
            }
            hmd_runtime::limit_x86_level(u8::MAX);
            let mut samples: Vec<[f64; 2]> = Vec::new();
            g.bench_function(BenchmarkId::new("paired", order), |b| {
                b.iter_custom(|iters| {
                    let ts = black_box(&ts);
                    let t0 = Instant::now();
                    for _ in 0..iters {
                        for ((t, j), s) in ts.iter().zip(&mut joints).zip(&mut status) {
                            $r::ik_flat(t, j, s);
                        }
                    }
                    let single = t0.elapsed();
                    let t1 = Instant::now();
                    for _ in 0..iters {
                        $r::ik_many(ts, &mut joints, &mut status).unwrap();
                    }
                    let many = t1.elapsed();
                    // Samples long enough for the clock (warm-up ones start at 1 iteration).
                    if (single + many).as_micros() >= 2000 {
                        let per =
                            |d: Duration| d.as_secs_f64() * 1e9 / (iters as f64 * N_BATCH as f64);
                        samples.push([per(single), per(many)]);
                    }
                    single + many
                })
            });
            if !samples.is_empty() {
                table.push((order, samples));
            }
        }};
    }
    order!(Kr6O0, 1);
    order!(Kr6O3, 4);
    g.finish();
    if !table.is_empty() {
        eprintln!("opw_batch/paired (KUKA KR6 R700 sixx, n = {N_BATCH}): ns per target (median over samples) and per-sample single / batch ratio: median [lower quartile, upper quartile]");
        eprintln!("| order | Rust single | Rust ik_many | single / batch | samples |");
        eprintln!("|---|---|---|---|---|");
        for (order, s) in table {
            let q = |f: &dyn Fn(&[f64; 2]) -> f64| common::quartiles(s.iter().map(f).collect());
            let r = q(&|x| x[0] / x[1]);
            eprintln!(
                "| {order} | {:.0} ns | {:.0} ns | {:.2}x [{:.2}, {:.2}] | {} |",
                q(&|x| x[0])[1],
                q(&|x| x[1])[1],
                r[1],
                r[0],
                r[2],
                s.len()
            );
        }
    }

    let ts: Vec<[f64; 72]> = path_targets::<4, 72>(&ours, &trajectory, N_PAR);
    let mut joints = vec![[0.0f64; 192]; N_PAR];
    let mut status = vec![[0u32; 8]; N_PAR];
    let mut g = c.benchmark_group("opw_batch_par");
    g.throughput(criterion::Throughput::Elements(N_PAR as u64));
    g.bench_function(BenchmarkId::new("rust_many", 3), |b| {
        b.iter(|| Kr6O3::ik_many(black_box(&ts), &mut joints, &mut status).unwrap())
    });
    g.bench_function(BenchmarkId::new("rust_many_par", 3), |b| {
        b.iter(|| Kr6O3::ik_many_par(0, black_box(&ts), &mut joints, &mut status).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench, batch);
criterion_main!(benches);
