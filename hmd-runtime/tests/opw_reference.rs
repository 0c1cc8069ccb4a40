//! `OpwArm::inverse` at order 0 (K = 1) against an implementation no one here wrote:
//! the `rs-opw-kinematics` crate (version 3, default features off), on random reachable
//! poses of the four shipped arms (KUKA KR6 R700 sixx, ABB IRB 2400/10, Fanuc
//! R-2000iB/200R, Stäubli TX40).
//!
//! # Parameters
//!
//! rs-opw-kinematics has the four arms built in (`Parameters::kuka_kr6_r700_sixx()`,
//! `irb2400_10()`, `fanuc_r2000ib_200r()`, `staubli_tx40()`); they are the independent
//! source here. `parameters_match_the_reference` checks against them the table of
//! `tests/opw_common` (the arms of our other OPW tests, built with our parameters) and the
//! `[opw]` tables of the robot files `examples/*.toml` (millimetres there).
//!
//! # Conventions mapping
//!
//! - Lengths `a1, a2, b, c1, c2, c3, c4`: the same symbols and signs in both (the
//!   Brandstötter et al. 2014 figure), metres here.
//! - Offsets and sign corrections: the same convention in both, model angle
//!   `q = sign * joint - offset`, joint `= sign * (q + offset)` (rs-opw's
//!   `try_forward` and `wrist_to_joints`, our `OpwArm` docs). The built-in values are
//!   used unchanged: no sign flip or offset shift is needed between the two.
//! - Poses: rs-opw's `Pose` is a glam translation `DVec3` and unit quaternion `DQuat`
//!   (3.0.0 depends on glam 0.32 and not on nalgebra at all). Its inverse turns
//!   the quaternion into a matrix with `DMat3::from_quat`; we do the same and hand the
//!   4 x 4 matrix `[[R, p], [0, 1]]` to `HyperState::from_homogeneous`, so both solvers see
//!   bit-identical rotation matrices. The pose is the flange (no tool, no base), `c4`
//!   beyond the wrist centre along the flange's z axis in both; the forward maps are
//!   also compared (`forward_kinematics_agree`).
//! - Angles: rs-opw wraps joints into [-pi, pi], we into (-pi, pi]; the wrist flip is
//!   `q4 + pi, -q5, q6 - pi` there and `q6 + pi` here. Angles are compared modulo 2 pi.
//! - Solutions: we return 8 fixed slots with status bits; rs-opw returns a list of
//!   distinct solutions (duplicates within 64 eps merged), each finite and checked by its
//!   forward kinematics (1e-6 of the arm's size, 1e-6 rad), and drops the rest (NaN
//!   from an out-of-range arc cosine, failed checks). Near `sin q5 = 0` (below 1e-6) it
//!   adds "pole" solutions with `q4`, `q6` split near its reference (zero).
//!
//! # What is compared
//!
//! On each pose (forward kinematics of joints uniform in (-pi, pi), rs-opw's forward
//! map), the 8 branches of `OpwArm::inverse` (taken from `inverse_kernel`, the same
//! joints and status without the forward-kinematics residuals; the two are checked equal,
//! and the residual of each valid branch below 1e-12, on the first 200 poses per arm):
//! every branch of ours marked valid (all status bits; valid implies finite) must
//! be within 1e-9 rad (max over the six joints, modulo 2 pi) of some solution of rs-opw,
//! and every solution of rs-opw (all finite) must be within 1e-9 of some valid branch of
//! ours: equal as sets. The solutions of rs-opw that match no valid branch of ours are
//! counted and classified: within 1e-6 of a branch of ours that our status rejected (a
//! singularity our order-aware rule refuses at order 0: counted, not a failure), or
//! near no branch of ours (a failure).
//!
//! `reference_ci` runs 2,000 poses per arm; `reference_10k` (ignored) 10^4 per arm:
//! `cargo test -p hmd-runtime --test opw_reference -- --ignored --nocapture`.
//!
//! # Measured (`reference_10k`, rs-opw-kinematics 3.0.0)
//!
//! | arm | poses | ours valid = matched | rs-opw solutions | max diff | rejected by ours (singular / wrist) | largest diff of a rejected branch |
//! |---|---|---|---|---|---|---|
//! | KUKA KR6 R700 sixx | 10^4 | 75,344 | 75,388 | 5.4e-12 | 44 (16 / 28) | 2.9e-12 |
//! | ABB IRB 2400/10 | 10^4 | 74,190 | 74,208 | 1.3e-11 | 18 (0 / 18) | 7.3e-12 |
//! | Fanuc R-2000iB/200R | 10^4 | 65,046 | 65,052 | 9.8e-12 | 6 (0 / 6) | 3.4e-10 |
//! | Stäubli TX40 | 10^4 | 79,794 | 80,000 | 7.3e-12 | 206 (128 / 78) | 4.6e-7 |
//!
//! No valid branch of ours without an rs-opw solution within 1e-9, no rs-opw solution
//! away from every branch of ours. rs-opw returned 8 or 4 solutions on every pose (4
//! exactly where our back-shoulder branches are unreachable: 1153, 1448, 3737 and 0
//! poses), never a NaN or an extra wrist-pole solution (no random pose came within
//! 1e-6 of `sin q5 = 0`). The rejected ones are solutions rs-opw returns where our
//! order-0 conditioning is below `opw_min_conditioning(0)` = 1.1e-5: our branch is there
//! and agrees to 1e-11 or better except at the worst conditioned (TX40 arm measure
//! 8e-10: 4.6e-7 apart, both solvers' error there being of order eps / m). The TX40
//! has many: with `a1 = 0` and `c2 = sqrt(a2^2 + c3^2)` a folded elbow puts the wrist
//! centre on the joint-1 axis, the shoulder and elbow factors of the arm measure vanish
//! together (like `2 cos^2(q3 / 2) |sin phi|`, phi the direction of the wrist centre
//! seen from joint 2), which puts about 0.18% of uniform joint samples below the
//! threshold on all 8 branches: 16 of the 10^4 poses (the 128 REGULAR rejections).

mod common;
mod opw_common;

use common::{angle_diff, Rng};
use core::f64::consts::PI;
use hmd_runtime::nalgebra::Matrix4;
use hmd_runtime::{Hmd, HyperState, OpwArm, Status};
use opw_common::{arm, published, Published};
use rs_opw_kinematics::glam::DMat3;
use rs_opw_kinematics::kinematic_traits::{Kinematics, Pose};
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

/// Largest joint difference (rad, modulo 2 pi) for two solutions to match.
const TOL: f64 = 1e-9;
/// A solution of rs-opw this close to a branch of ours that our status rejected is
/// that branch (rs-opw's own acceptance is 1e-6 in pose).
const NEAR: f64 = 1e-6;

/// Poses per arm on which `OpwArm::inverse` is checked equal to `inverse_kernel`.
const SAME_AS_INVERSE: usize = 200;

/// One shipped arm: our table entry, rs-opw's built-in parameters, our robot file.
struct Shipped {
    ours: Published,
    theirs: Parameters,
    robot_file: &'static str,
}

fn shipped() -> Vec<Shipped> {
    let theirs = [
        (Parameters::kuka_kr6_r700_sixx(), "kuka_kr6_r700_sixx.toml"),
        (Parameters::irb2400_10(), "abb_irb2400_10.toml"),
        (Parameters::fanuc_r2000ib_200r(), "fanuc_r2000ib_200r.toml"),
        (Parameters::staubli_tx40(), "staubli_tx40.toml"),
    ];
    published()
        .into_iter()
        .zip(theirs)
        .map(|(ours, (theirs, robot_file))| Shipped {
            ours,
            theirs,
            robot_file,
        })
        .collect()
}

fn lengths(p: &Parameters) -> [f64; 7] {
    [p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4]
}

/// `(lengths in metres, offsets, sign corrections)` of a robot file's `[opw]` table.
fn robot_file_opw(file: &str) -> ([f64; 7], [f64; 6], [i8; 6]) {
    let path = format!("{}/../examples/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let doc: toml::Table = text.parse().unwrap_or_else(|e| panic!("{path}: {e}"));
    let opw = doc["opw"].as_table().expect("[opw] table");
    let num = |v: &toml::Value| {
        v.as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .unwrap_or_else(|| panic!("{path}: not a number: {v}"))
    };
    let scale = match opw["unit"].as_str() {
        Some("mm") => 1e-3,
        Some("m") => 1.0,
        u => panic!("{path}: unit {u:?}"),
    };
    let l = ["a1", "a2", "b", "c1", "c2", "c3", "c4"].map(|k| num(&opw[k]) * scale);
    // Both optional in the robot-file format (src/files/opw.rs): offsets 0, signs +1.
    let six = |k: &str, default: f64| -> [f64; 6] {
        match opw.get(k) {
            None => [default; 6],
            Some(v) => {
                let a = v.as_array().unwrap_or_else(|| panic!("{path}: {k}"));
                assert_eq!(a.len(), 6, "{path}: {k}");
                core::array::from_fn(|i| num(&a[i]))
            }
        }
    };
    let offsets = six("offsets", 0.0);
    let signs = six("sign_corrections", 1.0).map(|x| x as i8);
    (l, offsets, signs)
}

#[test]
fn parameters_match_the_reference() {
    for s in shipped() {
        let (o, t) = (&s.ours, &s.theirs);
        let p = &o.p;
        let ours = [p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4];
        assert_eq!(ours, lengths(t), "{}: lengths", o.name);
        assert_eq!(o.offsets, t.offsets, "{}: offsets", o.name);
        assert_eq!(o.signs, t.sign_corrections, "{}: sign corrections", o.name);
        assert_eq!(t.dof, 6, "{}", o.name);
        let (l, offsets, signs) = robot_file_opw(s.robot_file);
        for (a, b) in l.iter().zip(lengths(t)) {
            assert!((a - b).abs() <= 1e-15, "{}: {l:?} vs {:?}", s.robot_file, t);
        }
        for (a, b) in offsets.iter().zip(t.offsets) {
            assert!(
                (a - b).abs() <= 1e-15,
                "{}: offsets {offsets:?}",
                s.robot_file
            );
        }
        assert_eq!(signs, t.sign_corrections, "{}", s.robot_file);
    }
}

/// The 4 x 4 matrix of an rs-opw pose, with the rotation matrix rs-opw's inverse uses.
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

/// Largest joint difference modulo 2 pi.
fn distance(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| angle_diff(*x, *y).abs())
        .fold(0.0, f64::max)
}

fn random_joints(rng: &mut Rng) -> [f64; 6] {
    core::array::from_fn(|_| rng.uniform(-PI, PI))
}

#[test]
fn forward_kinematics_agree() {
    let mut rng = Rng::new(0x0F0_5EF);
    for s in shipped() {
        let ours = arm(&s.ours);
        let theirs = OPWKinematics::new(s.theirs);
        let mut worst = 0.0f64;
        for _ in 0..500 {
            let j = random_joints(&mut rng);
            let g = ours
                .forward(&j.map(Hmd::<f64, 1>::constant))
                .pose_derivatives()[0];
            let h = homogeneous(&theirs.forward(&j));
            worst = worst.max((g - h).abs().max());
        }
        assert!(
            worst < 1e-12,
            "{}: forward maps differ by {worst:e}",
            s.ours.name
        );
    }
}

/// What a sweep found on one arm.
#[derive(Default, Debug)]
struct Tally {
    poses: usize,
    /// Branches of ours marked valid, and rs-opw's solutions.
    ours_valid: usize,
    theirs: usize,
    /// Pairs matched within TOL (ours valid -> theirs), and the largest difference.
    matched: usize,
    max_diff: f64,
    /// Branches of ours valid with no rs-opw solution within TOL.
    ours_unmatched: usize,
    /// rs-opw solutions near (NEAR) a branch of ours that our status rejected.
    theirs_rejected_by_ours: usize,
    /// rs-opw solutions within NEAR but not TOL of a valid branch of ours.
    theirs_near_valid: usize,
    /// rs-opw solutions near no branch of ours.
    theirs_unexplained: usize,
    /// Branches of ours not valid: status bits -> count (REACHABLE but not valid, etc.).
    ours_invalid: usize,
    ours_invalid_reachable: usize,
    /// rs-opw returned this many solutions: histogram 0..=16.
    theirs_counts: [usize; 17],
    /// Of those: REGULAR off (arm measure below `opw_min_conditioning(0)`), REGULAR on
    /// but NONDEGENERATE off (arm times wrist measure below it); the largest difference
    /// between rs-opw's solution and our rejected branch; the smallest arm measure.
    rejected_singular: usize,
    rejected_degenerate: usize,
    rejected_max_diff: f64,
    rejected_min_arm: f64,
    /// The first few failures, for the message.
    examples: Vec<String>,
}

fn sweep(s: &Shipped, ours: &OpwArm<f64>, poses: usize, seed: u64) -> Tally {
    let theirs = OPWKinematics::new(s.theirs);
    let mut rng = Rng::new(seed);
    let mut t = Tally {
        rejected_min_arm: f64::INFINITY,
        ..Tally::default()
    };
    for case in 0..poses {
        let j = random_joints(&mut rng);
        let pose = theirs.forward(&j);
        let target = HyperState::<1>::from_homogeneous(&homogeneous(&pose))
            .unwrap_or_else(|e| panic!("{} case {case}: target {e}", s.ours.name));
        // `OpwArm::inverse` is `inverse_kernel` plus the forward-kinematics residual of
        // each branch, which costs 45 times the solve in a debug build: the sweep uses the
        // kernel and checks on the first poses that `inverse` gives the same branches.
        let (joints, bits) = ours.inverse_kernel(target.tensor());
        if case < SAME_AS_INVERSE {
            let sol = ours.inverse(&target);
            for (slot, b) in sol.branches.iter().enumerate() {
                assert_eq!(b.status.0, bits[slot], "{} case {case}", s.ours.name);
                assert_eq!(b.joints, joints[slot], "{} case {case}", s.ours.name);
                if b.status.is_valid() {
                    assert!(b.fk_residual < 1e-12, "{} case {case}", s.ours.name);
                }
            }
        }
        let branches: Vec<([f64; 6], Status)> = (0..8)
            .map(|slot| (joints[slot].map(|q| q.re.c[0]), Status(bits[slot])))
            .collect();
        let refs = theirs.inverse(&pose);
        t.poses += 1;
        t.theirs += refs.len();
        t.theirs_counts[refs.len().min(16)] += 1;
        for (slot, (q, status)) in branches.iter().enumerate() {
            if !status.is_valid() {
                t.ours_invalid += 1;
                t.ours_invalid_reachable += usize::from(status.contains(Status::REACHABLE));
                continue;
            }
            t.ours_valid += 1;
            let d = refs
                .iter()
                .map(|r| distance(q, r))
                .fold(f64::INFINITY, f64::min);
            if d <= TOL {
                t.matched += 1;
                t.max_diff = t.max_diff.max(d);
            } else {
                t.ours_unmatched += 1;
                if t.examples.len() < 5 {
                    let c = ours.conditioning(&target)[slot];
                    t.examples.push(format!(
                        "case {case} joints {j:?}: our valid slot {slot} {q:?} is {d:e} from \
                         rs-opw's nearest ({} solutions); conditioning {c:?}",
                        refs.len()
                    ));
                }
            }
        }
        for r in &refs {
            let nearest = |valid: bool| {
                branches
                    .iter()
                    .filter(|(_, st)| st.is_valid() == valid)
                    .map(|(q, _)| distance(q, r))
                    .fold(f64::INFINITY, f64::min)
            };
            let (dv, dr) = (nearest(true), nearest(false));
            if dv <= TOL {
                continue;
            }
            if dv <= NEAR {
                t.theirs_near_valid += 1;
            } else if dr <= NEAR {
                t.theirs_rejected_by_ours += 1;
                let (slot, (q, st)) = branches
                    .iter()
                    .enumerate()
                    .filter(|(_, (q, st))| !st.is_valid() && distance(q, r) <= NEAR)
                    .min_by(|a, b| distance(&a.1 .0, r).total_cmp(&distance(&b.1 .0, r)))
                    .expect("a rejected branch within NEAR");
                let c = ours.conditioning(&target)[slot];
                t.rejected_max_diff = t.rejected_max_diff.max(distance(q, r));
                t.rejected_min_arm = t.rejected_min_arm.min(c.arm);
                if !st.contains(Status::REGULAR) {
                    t.rejected_singular += 1;
                } else if !st.contains(Status::NONDEGENERATE) {
                    t.rejected_degenerate += 1;
                }
            } else {
                t.theirs_unexplained += 1;
                if t.examples.len() < 5 {
                    t.examples.push(format!(
                        "case {case} joints {j:?}: rs-opw's {r:?} is {dv:e} from our valid \
                         branches, {dr:e} from the others"
                    ));
                }
            }
        }
    }
    t
}

fn run(poses: usize, seed: u64) {
    for (i, s) in shipped().iter().enumerate() {
        let ours = arm(&s.ours);
        let t = sweep(s, &ours, poses, seed + i as u64);
        println!("{}: {t:?}", s.ours.name);
        let what = format!("{}: {t:?}", s.ours.name);
        assert_eq!(t.poses, poses);
        // Random poses are almost never near a singularity: most branches are valid.
        assert!(t.ours_valid * 10 >= poses * 8 * 7, "{what}");
        assert_eq!(t.ours_unmatched, 0, "{what}");
        assert_eq!(t.theirs_unexplained, 0, "{what}");
        assert_eq!(t.theirs_near_valid, 0, "{what}");
        // Only rs-opw solutions at a singularity our order-0 rule refuses may be unmatched
        // (conditioning below opw_min_conditioning(0) = 1.1e-5): a small fraction of
        // random poses, largest on the TX40 (0.26%; see Measured in the module docs).
        assert_eq!(
            t.theirs_rejected_by_ours,
            t.rejected_singular + t.rejected_degenerate,
            "{what}"
        );
        assert!(t.theirs_rejected_by_ours * 100 <= t.theirs, "{what}");
        assert_eq!(
            t.matched + t.ours_unmatched,
            t.ours_valid,
            "{what}: bookkeeping"
        );
    }
}

#[test]
fn reference_ci() {
    run(2000, 0x0A0_5EED);
}

#[test]
#[ignore = "10^4 poses per arm: run with --ignored --nocapture and report"]
fn reference_10k() {
    run(10_000, 0x10_000);
}
