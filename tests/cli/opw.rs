//! `hmd solve`, `fk`, `check` and `import-urdf` on OPW arms (6R, spherical wrist), run as
//! a user runs them. References are computed here: the arms are built with hmd-runtime
//! from the published parameters written in this file (not from the robot files), and
//! the URDF's forward kinematics from its own transforms with nalgebra.

use crate::common::*;
use hmd_runtime::nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use hmd_runtime::{residual, DualTensor, Hmd, HyperState, OpwArm, OpwParameters};
use serde_json::{json, Value};
use std::f64::consts::{FRAC_PI_2, PI};

/// The shipped robot files and their published parameters (rs-opw-kinematics,
/// parameters_robots.rs), in metres.
pub(crate) fn shipped() -> Vec<(&'static str, OpwArm<f64>)> {
    let p = |a1, a2, b, c1, c2, c3, c4| OpwParameters {
        a1,
        a2,
        b,
        c1,
        c2,
        c3,
        c4,
    };
    let off3 = [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0];
    vec![
        (
            "examples/kuka_kr6_r700_sixx.toml",
            OpwArm::new(
                p(0.025, -0.035, 0.0, 0.400, 0.315, 0.365, 0.080),
                [0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
                [-1, 1, 1, -1, 1, -1],
            )
            .unwrap(),
        ),
        (
            "examples/abb_irb2400_10.toml",
            OpwArm::new(
                p(0.100, -0.135, 0.0, 0.615, 0.705, 0.755, 0.085),
                off3,
                [1; 6],
            )
            .unwrap(),
        ),
        (
            "examples/fanuc_r2000ib_200r.toml",
            OpwArm::new(
                p(0.720, -0.225, 0.0, 0.600, 1.075, 1.280, 0.235),
                off3,
                [1; 6],
            )
            .unwrap(),
        ),
        (
            "examples/staubli_tx40.toml",
            OpwArm::new(p(0.0, 0.0, 0.035, 0.320, 0.225, 0.225, 0.065), off3, [1; 6]).unwrap(),
        ),
    ]
}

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

fn jets<const K: usize>(rng: &mut Rng, angles: [f64; 6]) -> [Hmd<f64, K>; 6] {
    angles.map(|a| {
        let mut c = [0.0; K];
        c[0] = a;
        for ck in c.iter_mut().skip(1) {
            *ck = rng.uniform(-0.5, 0.5);
        }
        Hmd::from_coefficients(c, [0.0; K])
    })
}

fn tensor_json<const K: usize>(t: &DualTensor<f64, K>) -> Value {
    let rows: Vec<Value> =
        t.0.iter()
            .map(|row| {
                Value::Array(
                    row.iter()
                        .map(|h| json!({"re": h.re.c.to_vec(), "du": h.du.c.to_vec()}))
                        .collect(),
                )
            })
            .collect();
    json!({ "target": rows })
}

fn joints_json<const K: usize>(j: &[Hmd<f64, K>; 6]) -> Value {
    let v: Vec<Value> = j
        .iter()
        .map(|h| json!({"re": h.re.c.to_vec(), "du": h.du.c.to_vec()}))
        .collect();
    json!({ "joints": v })
}

fn joints6<const K: usize>(v: &Value) -> [Hmd<f64, K>; 6] {
    let j = v["joints"].as_array().unwrap();
    assert_eq!(j.len(), 6);
    core::array::from_fn(|i| hmd_of::<K>(&j[i]))
}

fn distance6<const K: usize>(a: &[Hmd<f64, K>; 6], b: &[Hmd<f64, K>; 6]) -> f64 {
    let mut w = 0.0f64;
    for (x, y) in a.iter().zip(b) {
        w = w.max(angle_distance(x.re.c[0], y.re.c[0]));
        for k in 1..K {
            w = w.max((x.re.c[k] - y.re.c[k]).abs());
        }
    }
    if w.is_nan() {
        f64::INFINITY
    } else {
        w
    }
}

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let f = dir.join(name);
    std::fs::write(&f, text).unwrap();
    f.to_str().unwrap().to_string()
}

#[test]
fn solve_on_shipped_arms_recovers_the_generating_joints() {
    let dir = scratch("opw_solve");
    let mut rng = Rng(12);
    for (file, arm) in shipped() {
        for case in 0..3 {
            // Joint values away from the wrist singularity (|q5| not near 0 or pi).
            let mut angles: [f64; 6] = core::array::from_fn(|_| rng.uniform(-2.5, 2.5));
            angles[4] = rng.uniform(0.4, 2.5) * if case == 1 { -1.0 } else { 1.0 };
            angles[2] = rng.uniform(-1.0, 1.0);
            let truth = jets::<4>(&mut rng, angles);
            let target = arm.forward_tensor(&truth);
            let t = write(&dir, "t.json", &tensor_json(&target).to_string());
            let (code, out, err) = hmd(&["solve", "--robot", file, "--target", &t, "--json"]);
            assert_eq!(code, 0, "{file}: {err}");
            let v: Value = serde_json::from_str(&out).unwrap();
            assert_eq!(v["order"], 3);
            let br = v["branches"].as_array().unwrap();
            assert_eq!(br.len(), 8);
            let mut best = f64::INFINITY;
            for (slot, b) in br.iter().enumerate() {
                assert_eq!(b["slot"], slot);
                let joints = b["joints"].as_array().unwrap();
                assert_eq!(joints.len(), 6);
                for j in joints {
                    assert_eq!(j["re"].as_array().unwrap().len(), 4);
                    assert!(j["du"].as_array().unwrap().iter().all(|x| x == 0.0));
                }
                if b["valid"] == true {
                    assert_eq!(b["status"], 15);
                    let q = joints6::<4>(b);
                    // Forward kinematics of the printed joints, recomputed here.
                    let r = residual(&arm.forward_tensor(&q), &target);
                    assert!(r < 1e-9, "{file} case {case} slot {slot}: FK residual {r}");
                    assert!(b["fk_residual"].as_f64().unwrap() < 1e-9);
                    best = best.min(distance6(&q, &truth));
                }
            }
            assert!(
                best < 1e-9,
                "{file} case {case}: no branch is the truth ({best})"
            );
        }
    }
}

/// The largest error of `got` against `truth` relative to `max(1, |value|)`, angles
/// modulo 2 pi.
fn relative_error<const K: usize>(got: &[Hmd<f64, K>; 6], truth: &[Hmd<f64, K>; 6]) -> f64 {
    let mut worst = 0.0f64;
    for (g, t) in got.iter().zip(truth) {
        let d0 = (g.re.c[0] - t.re.c[0]).rem_euclid(2.0 * PI);
        worst = worst.max(d0.min(2.0 * PI - d0) / t.re.c[0].abs().max(1.0));
        for k in 1..K {
            worst = worst.max((g.re.c[k] - t.re.c[k]).abs() / t.re.c[k].abs().max(1.0));
        }
    }
    worst
}

/// `hmd solve --json` on an OPW arm gives every slot an `error_estimate`: a number for a
/// reachable, finite slot (valid exactly when it is at most 1e-9, and never below the
/// error of the branch that gives back the generating joints), null where the slot is
/// out of reach. Near the wrist singularity the estimate rises above 1e-9 and the slot
/// is not valid.
#[test]
fn solve_json_has_the_opw_error_estimate() {
    let dir = scratch("opw_error_estimate");
    let (file, arm) = &shipped()[0];
    let mut rng = Rng(41);
    // q5 = 0.8 (well conditioned), 1e-3 (at order 3 beyond opw_min_conditioning = 0.058),
    // and the same target with the translation tripled (out of reach on every slot).
    for (case, q5) in [(0, 0.8), (1, 1e-3), (2, 0.8)] {
        let truth = jets::<4>(&mut rng, [0.3, -1.2, 0.7, 0.2, q5, -1.1]);
        let mut target = arm.forward_tensor(&truth);
        if case == 2 {
            for h in target.0.iter_mut().flatten() {
                h.du = h.du.scale(3.0);
            }
        }
        let t = write(&dir, "t.json", &tensor_json(&target).to_string());
        let (code, out, err) = hmd(&["solve", "--robot", file, "--target", &t, "--json"]);
        let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {err}"));
        let mut nearest = (f64::INFINITY, f64::NAN);
        let mut numbers = 0;
        for (slot, b) in v["branches"].as_array().unwrap().iter().enumerate() {
            let w = format!("case {case} slot {slot}: {b}");
            let status = b["status"].as_u64().unwrap();
            // REACHABLE (1) and FINITE (8).
            let solvable = status & 9 == 9;
            let e = &b["error_estimate"];
            assert!(b.get("error_estimate").is_some(), "{w}");
            if !solvable {
                assert!(e.is_null(), "{w}");
                continue;
            }
            numbers += 1;
            let e = e.as_f64().unwrap();
            assert!(e > 0.0, "{w}");
            assert_eq!(status == 15, e <= 1e-9, "{w}");
            if b["valid"] == true {
                assert!(e <= 1e-9, "{w}");
            }
            let q = joints6::<4>(b);
            let d = distance6(&q, &truth);
            if d < nearest.0 {
                nearest = (d, e);
            }
            let got = relative_error(&q, &truth);
            if d < 1e-3 {
                assert!(got <= e, "{w}: error {got:e} above the estimate");
            }
        }
        match case {
            0 => {
                assert_eq!(code, 0, "{err}");
                assert!(nearest.0 < 1e-9 && nearest.1 <= 1e-9, "{nearest:?}");
            }
            1 => {
                // Not valid: the estimate says why (|sin q5| = 1e-3).
                assert!(nearest.0 < 1e-3 && nearest.1 > 1e-9, "{nearest:?}");
            }
            _ => {
                assert_eq!(code, 2, "{out}");
                assert_eq!(numbers, 0, "{out}");
            }
        }
        if case < 2 {
            // Not every slot reaches this target; the generating one does.
            assert!(numbers >= 1, "case {case}: {out}");
        }
    }
}

#[test]
fn slot_names_and_text_output() {
    let dir = scratch("opw_text");
    let (_, arm) = &shipped()[1];
    let mut rng = Rng(3);
    let truth = jets::<3>(&mut rng, [0.3, 0.2, 0.4, 0.5, 0.8, -0.3]);
    let t = write(
        &dir,
        "t.json",
        &tensor_json(&arm.forward_tensor(&truth)).to_string(),
    );
    let (code, out, _) = hmd(&[
        "solve",
        "--robot",
        "examples/abb_irb2400_10.toml",
        "--target",
        &t,
    ]);
    assert_eq!(code, 0);
    for (slot, name) in [
        (0, "shoulder front, elbow up, no wrist flip"),
        (3, "shoulder front, elbow down, wrist flip"),
        (5, "shoulder back, elbow up, wrist flip"),
        (7, "shoulder back, elbow down, wrist flip"),
    ] {
        assert!(out.contains(&format!("Branch {slot}: {name}\n")), "{out}");
    }
    assert_eq!(out.matches("forward-kinematics residual").count(), 8);
    assert_eq!(
        out.matches("estimated relative error (least accurate coefficient): ")
            .count(),
        8,
        "{out}"
    );
    assert!(out.contains("theta''"), "{out}");
    let (_, js, _) = hmd(&[
        "solve",
        "--robot",
        "examples/abb_irb2400_10.toml",
        "--target",
        &t,
        "--json",
    ]);
    let v: Value = serde_json::from_str(&js).unwrap();
    assert_eq!(
        v["branches"][6]["configuration"],
        "shoulder back, elbow down, no wrist flip"
    );
    // No limits in this file: `limits` is null.
    assert!(v["branches"]
        .as_array()
        .unwrap()
        .iter()
        .all(|b| b["limits"].is_null()));
}

#[test]
fn fk_takes_six_joints_and_matches_the_published_arm() {
    let dir = scratch("opw_fk");
    let mut rng = Rng(5);
    for (file, arm) in shipped() {
        let angles: [f64; 6] = core::array::from_fn(|_| rng.uniform(-PI, PI));
        let q = jets::<3>(&mut rng, angles);
        let j = write(&dir, "j.json", &joints_json(&q).to_string());
        let (code, out, err) = hmd(&["fk", "--robot", file, "--joints", &j, "--json"]);
        assert_eq!(code, 0, "{err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        let mut got = DualTensor::<f64, 3>::zero();
        for r in 0..3 {
            for c in 0..3 {
                got.0[r][c] = hmd_of::<3>(&v["target"][r][c]);
            }
        }
        // The robot file's arm is the published one.
        let e = residual(&got, &arm.forward_tensor(&q));
        assert!(e < 1e-13, "{file}: {e}");
    }
    // The shipped joints example round-trips through fk and solve.
    let (code, out, _) = hmd(&[
        "fk",
        "--robot",
        "examples/kuka_kr6_r700_sixx.toml",
        "--joints",
        "examples/kuka_kr6_joints.json",
        "--json",
    ]);
    assert_eq!(code, 0);
    let t = write(&dir, "t.json", &out);
    let (code, out, _) = hmd(&[
        "solve",
        "--robot",
        "examples/kuka_kr6_r700_sixx.toml",
        "--target",
        &t,
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&out).unwrap();
    let jt: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("examples/kuka_kr6_joints.json")).unwrap(),
    )
    .unwrap();
    let truth = joints6::<4>(&jt);
    let d = v["branches"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["valid"] == true)
        .map(|b| distance6(&joints6::<4>(b), &truth))
        .fold(f64::INFINITY, f64::min);
    assert!(d < 1e-9, "{d}");
    // Three joints for an OPW arm, or a non-zero du: errors.
    let three = write(
        &dir,
        "three.json",
        r#"{"joints": [{"re": [0], "du": [0]}, {"re": [0], "du": [0]}, {"re": [0], "du": [0]}]}"#,
    );
    let (code, _, err) = hmd(&[
        "fk",
        "--robot",
        "examples/staubli_tx40.toml",
        "--joints",
        &three,
    ]);
    assert_eq!(code, 65);
    assert!(
        err.contains("joints: an OPW arm needs 6 joints, the file has 3"),
        "{err}"
    );
    let mut q0 = [Hmd::<f64, 1>::zero(); 6];
    q0[2].du.c[0] = 0.1;
    let du = write(&dir, "du.json", &joints_json(&q0).to_string());
    let (code, _, err) = hmd(&[
        "fk",
        "--robot",
        "examples/staubli_tx40.toml",
        "--joints",
        &du,
    ]);
    assert_eq!(code, 65);
    assert!(err.contains("joint 3: du: du[0] = 0.1"), "{err}");
}

#[test]
fn limits_are_reported_per_valid_branch() {
    let dir = scratch("opw_limits");
    let (_, arm) = &shipped()[0];
    let text = std::fs::read_to_string(root().join("examples/kuka_kr6_r700_sixx.toml")).unwrap();
    // Tight velocity and acceleration limits on top of the data sheet's positions.
    let tight = format!(
        "{text}acceleration = [100.0, 100.0, 100.0, 100.0, 100.0, 0.5]\njerk = [1e3, 1e3, 1e3, 1e3, 1e3, 1e3]\n"
    )
    .replacen("velocity = [6.283185307179586,", "velocity = [0.3,", 1);
    let robot = write(&dir, "tight.toml", &tight);
    // Joint 1 velocity 0.4 (> 0.3); joint 6 acceleration 2 * 0.4 = 0.8 (> 0.5).
    let mut truth = [Hmd::<f64, 3>::zero(); 6];
    let angles = [0.3, -1.2, 0.7, 0.2, 0.9, -1.1];
    for i in 0..6 {
        truth[i].re.c = [angles[i], 0.1, 0.05];
    }
    truth[0].re.c[1] = 0.4;
    truth[5].re.c[2] = 0.4;
    let t = write(
        &dir,
        "t.json",
        &tensor_json(&arm.forward_tensor(&truth)).to_string(),
    );
    let (code, out, err) = hmd(&["solve", "--robot", &robot, "--target", &t, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let mut seen = false;
    for b in v["branches"].as_array().unwrap() {
        if b["valid"] != true {
            assert!(b["limits"].is_null());
            continue;
        }
        let q = joints6::<3>(b);
        let l = &b["limits"];
        // Order 2: jerk is given but cannot be checked.
        assert_eq!(l["not_checked"], json!(["jerk"]));
        let viol = l["violations"].as_array().unwrap();
        assert_eq!(l["within"], viol.is_empty());
        // Recompute here which derivative bounds the branch exceeds (k! c_k).
        // The data sheet's speeds (deg/s), joint 1 replaced by 0.3 rad/s.
        let mut vel = [360.0f64, 300.0, 360.0, 381.0, 388.0, 615.0].map(f64::to_radians);
        vel[0] = 0.3;
        let acc = [100.0, 100.0, 100.0, 100.0, 100.0, 0.5];
        for (j, h) in q.iter().enumerate() {
            for (k, bound, name) in [(1, vel[j], "velocity"), (2, acc[j], "acceleration")] {
                let value = h.re.c[k] * if k == 2 { 2.0 } else { 1.0 };
                let listed = viol
                    .iter()
                    .any(|x| x["joint"] == j + 1 && x["quantity"] == name);
                assert_eq!(
                    listed,
                    value.abs() > bound,
                    "joint {} {name} {value}",
                    j + 1
                );
            }
        }
        if distance6(&q, &truth) < 1e-9 {
            seen = true;
            let names: Vec<(u64, &str)> = viol
                .iter()
                .map(|x| {
                    (
                        x["joint"].as_u64().unwrap(),
                        x["quantity"].as_str().unwrap(),
                    )
                })
                .collect();
            assert_eq!(names, vec![(1, "velocity"), (6, "acceleration")]);
            let a6 = viol
                .iter()
                .find(|x| x["quantity"] == "acceleration")
                .unwrap();
            assert!((a6["value"].as_f64().unwrap() - 0.8).abs() < 1e-9);
            assert_eq!(a6["upper"], 0.5);
        }
    }
    assert!(seen);
    let (_, text_out, _) = hmd(&["solve", "--robot", &robot, "--target", &t]);
    assert!(text_out.contains("limits: EXCEEDED"), "{text_out}");
    assert!(
        text_out.contains("joint 6 acceleration: theta'' = 0.800000"),
        "{text_out}"
    );
}

#[test]
fn limits_follow_the_magnitude_rule_of_every_number() {
    // A finite [limits] value beyond 1e100 (squared or divided by, it overflows) is refused
    // like any other number of a robot file, naming the key, the joint and the position;
    // inf stays "no limit".
    let dir = scratch("opw_limit_magnitude");
    let text = std::fs::read_to_string(root().join("examples/kuka_kr6_r700_sixx.toml")).unwrap();
    let cases = [
        (
            "velocity = [6.283185307179586,",
            "velocity = [1e300,",
            "velocity",
            "limits.velocity: joint 1: is 1e300, beyond the limit 1e100",
        ),
        (
            "[-3.3161255787892263, 0.7853981633974483]",
            "[-3.3161255787892263, 1e101]",
            "position",
            "limits.position: joint 2: upper is 1e101, beyond the limit 1e100",
        ),
        (
            "velocity = [6.283185307179586,",
            "jerk = [1, 1, 1, 1, 1, -1e200]\nvelocity = [6.283185307179586,",
            "jerk",
            "limits.jerk: joint 6: -1e200 must be positive",
        ),
        (
            "velocity = [6.283185307179586,",
            "acceleration = [1, 1, 1, 1, 1e200, 1]\nvelocity = [6.283185307179586,",
            "acceleration",
            "limits.acceleration: joint 5: is 1e200, beyond the limit 1e100",
        ),
    ];
    for (from, to, key, msg) in cases {
        let bad = text.replacen(from, to, 1);
        assert_ne!(bad, text);
        let f = write(&dir, "bad.toml", &bad);
        let line = bad.lines().position(|l| l.starts_with(key)).unwrap() + 1;
        for cmd in [
            &["check", "--robot", &f][..],
            &[
                "trajectory",
                "--robot",
                &f,
                "--path",
                "examples/kuka_kr6_path.toml",
                "--out",
                "-",
            ],
        ] {
            let (code, _, err) = hmd(cmd);
            assert_eq!(code, 65, "{cmd:?}: {err}");
            let want = format!("{f}:{line}:");
            assert!(
                err.contains(&want) && err.contains(msg),
                "want {want} {msg}: {err}"
            );
        }
    }
    // inf is no limit, and 1e100 itself is within the rule.
    let ok = text
        .replacen("velocity = [6.283185307179586,", "velocity = [inf,", 1)
        .replacen(
            "[-2.9670597283903604, 2.9670597283903604]",
            "[-inf, 1e100]",
            1,
        );
    let f = write(&dir, "ok.toml", &ok);
    let (code, out, err) = hmd(&["check", "--robot", &f]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("velocity: [inf,"), "{out}");
    // So are the limits import-urdf copies from a URDF.
    let urdf = std::fs::read_to_string(root().join("examples/kuka_kr6_r700_sixx.urdf"))
        .unwrap()
        .replacen("velocity=\"6.283185307179586\"", "velocity=\"1e300\"", 1);
    let u = write(&dir, "big.urdf", &urdf);
    let (code, _, err) = hmd(&["import-urdf", &u]);
    assert_eq!(code, 65, "{err}");
    assert!(
        err.contains("velocity limit 1e300 is beyond 1e100") && !err.contains("internal error"),
        "{err}"
    );
}

#[test]
fn bad_opw_tables_give_file_line_column() {
    let dir = scratch("opw_bad");
    let text = std::fs::read_to_string(root().join("examples/abb_irb2400_10.toml")).unwrap();
    let cases = [
        ("c2 = 705", "c2 = 0", "c2 = ", 6, "opw.c2: c2 = 0 mm"),
        (
            "c2 = 705",
            "c2 = 1e80",
            "[opw]",
            1,
            "opw: the lengths' magnitudes sum to",
        ),
        (
            "unit = \"mm\"",
            "unit = \"cm\"",
            "unit = ",
            8,
            "opw.unit: unknown unit \"cm\"",
        ),
        ("c3 = 755", "c3 = \"x\"", "c3 = ", 6, "TOML syntax error"),
        (
            "c4 = 85\n",
            "c4 = 85\nsign_corrections = [1, 1, 1, 1, 1]\n",
            "sign_corrections",
            20,
            "opw.sign_corrections: needs 6 values",
        ),
    ];
    for (from, to, key, col, msg) in cases {
        let bad = text.replacen(from, to, 1);
        let f = write(&dir, "bad.toml", &bad);
        let line = bad.lines().position(|l| l.starts_with(key)).unwrap() + 1;
        for cmd in [
            &["check", "--robot", &f][..],
            &["emit-c", "--robot", &f, "--order", "1"][..],
            &[
                "solve",
                "--robot",
                &f,
                "--target",
                "examples/paper_target.json",
            ],
        ] {
            let (code, _, err) = hmd(cmd);
            assert_eq!(code, 65, "{err}");
            let want = format!("{f}:{line}:{col}: ");
            assert!(
                err.contains(&want) && err.contains(msg),
                "want {want} {msg}: {err}"
            );
        }
    }
    // emit-c reads OPW robot files too (tests/cli/emit.rs checks its kernels).
    let (code, h, err) = hmd(&[
        "emit-c",
        "--robot",
        "examples/abb_irb2400_10.toml",
        "--order",
        "1",
        "--prefix",
        "irb",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(h.contains("OPW arm") && h.contains("#define IRB_STATUS_LEN 8"));
    // check on a good file.
    let (code, out, _) = hmd(&["check", "--robot", "examples/staubli_tx40.toml"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("b = 0.035") && out.contains("OK: the closed-form OPW inverse"),
        "{out}"
    );
}

// ---------------------------------------------------------------------------------------
// import-urdf

/// The URDF's forward kinematics from base_link to tool0, from its own transforms.
fn urdf_fk(robot: &urdf_rs::Robot, q: &[f64; 6]) -> Isometry3<f64> {
    let mut path = vec![];
    let mut link = "tool0".to_string();
    while link != "base_link" {
        let j = robot.joints.iter().find(|j| j.child.link == link).unwrap();
        path.push(j);
        link = j.parent.link.clone();
    }
    path.reverse();
    let mut t = Isometry3::identity();
    let mut i = 0;
    for j in path {
        let o = &j.origin;
        t *= Isometry3::from_parts(
            Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
            UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]),
        );
        if j.joint_type == urdf_rs::JointType::Revolute {
            let axis =
                Unit::new_normalize(Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]));
            t *= UnitQuaternion::from_axis_angle(&axis, q[i]);
            i += 1;
        }
    }
    assert_eq!(i, 6);
    t
}

/// Largest position and rotation difference between the imported arm's FK and the URDF's.
fn fk_difference(arm: &OpwArm<f64>, robot: &urdf_rs::Robot, samples: usize) -> (f64, f64) {
    let mut rng = Rng(77);
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..samples {
        let q: [f64; 6] = core::array::from_fn(|_| rng.uniform(-PI, PI));
        let g = arm
            .forward(&q.map(Hmd::<f64, 1>::constant))
            .pose_derivatives()[0];
        let u = urdf_fk(robot, &q).to_homogeneous();
        let mut dp = 0.0f64;
        let mut dr = 0.0f64;
        for r in 0..3 {
            dp = dp.max((g[(r, 3)] - u[(r, 3)]).abs());
            for c in 0..3 {
                dr = dr.max((g[(r, c)] - u[(r, c)]).abs());
            }
        }
        worst = (worst.0.max(dp), worst.1.max(dr));
    }
    worst
}

fn import(urdf: &str, out: &str) -> (i32, String, String) {
    hmd(&["import-urdf", urdf, "--out", out])
}

#[test]
fn import_urdf_example_is_an_exact_opw_arm() {
    let dir = scratch("opw_import");
    let out = dir.join("kr6.toml");
    let out = out.to_str().unwrap();
    let (code, stdout, err) = import("examples/kuka_kr6_r700_sixx.urdf", out);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "{err}");
    assert!(
        stdout.contains("Distance from an exact OPW arm"),
        "{stdout}"
    );
    // The TOML reads back, and round-trips through to_toml exactly.
    let robot = hmd::files::OpwRobot::from_file(out).unwrap();
    // Without --out the same TOML goes to stdout and the report to stderr.
    let (code, toml_out, report) = hmd(&["import-urdf", "examples/kuka_kr6_r700_sixx.urdf"]);
    assert_eq!(code, 0);
    assert_eq!(toml_out, std::fs::read_to_string(out).unwrap());
    assert!(
        report.contains("Distance from an exact OPW arm"),
        "{report}"
    );
    let again = hmd::files::OpwRobot::from_toml_str(&robot.to_toml(), "again").unwrap();
    assert_eq!(again, robot);
    assert_eq!(robot.name, "kuka_kr6_r700_sixx");
    // The published KR6 parameters come out (the URDF was built from them).
    let (_, published) = &shipped()[0];
    let (p, e) = (robot.parameters, published.parameters());
    for (a, b) in [
        (p.a1, e.a1),
        (p.a2, e.a2),
        (p.b, e.b),
        (p.c1, e.c1),
        (p.c2, e.c2),
        (p.c3, e.c3),
        (p.c4, e.c4),
    ] {
        assert!((a - b).abs() < 1e-12, "{p:?}");
    }
    assert_eq!(robot.sign_corrections, [-1, 1, 1, -1, 1, -1]);
    // Limits copied from the URDF.
    let lim = robot.limits.position.unwrap();
    assert!(
        (lim[1][0] + 190f64.to_radians()).abs() < 1e-12
            && (lim[1][1] - 45f64.to_radians()).abs() < 1e-12
    );
    assert!((robot.limits.velocity.unwrap()[5] - 615f64.to_radians()).abs() < 1e-12);
    // FK of the imported arm equals the URDF's own transforms at random joint values.
    let urdf = urdf_rs::read_file(root().join("examples/kuka_kr6_r700_sixx.urdf")).unwrap();
    let arm = robot.arm().unwrap();
    let (dp, dr) = fk_difference(&arm, &urdf, 300);
    assert!(dp < 1e-12 && dr < 1e-12, "{dp} {dr}");
    // The imported file solves like the shipped one.
    let mut rng = Rng(9);
    let truth = jets::<3>(&mut rng, [0.4, -1.0, 0.5, 0.3, 1.0, 0.2]);
    let t = write(
        &dir,
        "t.json",
        &tensor_json(&arm.forward_tensor(&truth)).to_string(),
    );
    let (code, js, _) = hmd(&["solve", "--robot", out, "--target", &t, "--json"]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&js).unwrap();
    let found = v["branches"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["valid"] == true)
        .any(|b| distance6(&joints6::<3>(b), &truth) < 1e-9);
    assert!(found);
    // The target is also reached by the URDF's own FK at the solved joints.
    let st = HyperState::from_tensor(arm.forward_tensor(&truth)).unwrap();
    let g = st.pose_derivatives()[0];
    let q0 = truth.map(|h| h.re.c[0]);
    let u = urdf_fk(&urdf, &q0).to_homogeneous();
    for r in 0..3 {
        for c in 0..4 {
            assert!((g[(r, c)] - u[(r, c)]).abs() < 1e-12);
        }
    }
}

#[test]
fn import_urdf_miscalibrated_copy_warns_with_the_size() {
    let dir = scratch("opw_import_mis");
    let text = std::fs::read_to_string(root().join("examples/kuka_kr6_r700_sixx.urdf")).unwrap();
    // Joint a3 tilted by 0.2 mrad about x and shifted 0.2 mm sideways (a calibrated arm).
    let mis = text.replacen(
        r#"<origin xyz="0.315 0 0" rpy="0 0 0"/>"#,
        r#"<origin xyz="0.315 0.0002 0" rpy="0.0002 0 0"/>"#,
        1,
    );
    assert_ne!(mis, text);
    let f = write(&dir, "mis.urdf", &mis);
    let out = dir.join("mis.toml");
    let out = out.to_str().unwrap();
    let (code, stdout, err) = import(&f, out);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("hmd: warning:") && err.contains("is not an exact OPW arm"),
        "{err}"
    );
    // The tilt is reported where it is, with its size.
    assert!(err.contains("2.000e-4 rad (joint 3)"), "{err}");
    assert!(stdout.contains("joint 3 (joint_a3):"), "{stdout}");
    let robot = hmd::files::OpwRobot::from_file(out).unwrap();
    // The sideways shift becomes the lateral offset b (exact in OPW terms), less the
    // 0.035 m * 0.2 mrad that the tilt moves the wrist centre.
    let b = 0.0002 - 0.035 * 0.0002f64.sin();
    assert!(
        (robot.parameters.b - b).abs() < 1e-9,
        "{:?}",
        robot.parameters
    );
    // Its FK is close to the URDF's (the size of the misalignment), not equal.
    let urdf = urdf_rs::read_from_string(&mis).unwrap();
    let (dp, dr) = fk_difference(&robot.arm().unwrap(), &urdf, 300);
    assert!(dp < 1e-3 && dr < 1e-3, "{dp} {dr}");
    assert!(dp > 1e-6 || dr > 1e-6, "{dp} {dr}");
    // With a tighter tolerance it is rejected.
    let (code, _, err) = hmd(&["import-urdf", &f, "--out", out, "--angle-tolerance", "1e-5"]);
    assert_eq!(code, 65);
    assert!(err.contains("not an OPW arm within the tolerance"), "{err}");
}

#[test]
fn import_urdf_names_a_missing_tip_or_base_and_lists_the_links() {
    let urdf = "examples/kuka_kr6_r700_sixx.urdf";
    let below = "\"link_1\", \"link_2\", \"link_3\", \"link_4\", \"link_5\", \"link_6\", \"flange\", \"tool0\"";
    // A link that is not in the URDF: said so (it was "not below link base_link"), with
    // the links a tip can be.
    let (code, out, err) = hmd(&["import-urdf", urdf, "--tip", "nolink"]);
    assert_eq!(code, 65, "{err}");
    assert!(out.is_empty());
    assert!(
        err.contains("--tip \"nolink\": no link named \"nolink\" in the URDF")
            && err.contains(&format!("the links below the base \"base_link\": {below}")),
        "{err}"
    );
    // A link of the URDF that is not below the base.
    let (code, _, err) = hmd(&["import-urdf", urdf, "--base", "link_3", "--tip", "link_1"]);
    assert_eq!(code, 65, "{err}");
    assert!(
        err.contains("link \"link_1\" is not below the base \"link_3\"")
            && err.contains("\"link_4\", \"link_5\", \"link_6\", \"flange\", \"tool0\""),
        "{err}"
    );
    // A base that is not in the URDF: its links.
    let (code, _, err) = hmd(&["import-urdf", urdf, "--base", "nolink"]);
    assert_eq!(code, 65, "{err}");
    assert!(
        err.contains(&format!(
            "no link named \"nolink\" in the URDF; its links: \"base_link\", {below}"
        )),
        "{err}"
    );
}

#[test]
fn import_urdf_rejects_non_opw_arms() {
    let dir = scratch("opw_import_bad");
    let text = std::fs::read_to_string(root().join("examples/kuka_kr6_r700_sixx.urdf")).unwrap();
    // A wrist offset of 0.11 m between joints 4 and 5 (a UR-like, non-spherical wrist).
    let cases = [
        (
            text.replacen(
                r#"<origin xyz="0.365 0 0" rpy="0 0 0"/>"#,
                r#"<origin xyz="0.365 0.11 0" rpy="0 0 0"/>"#,
                1,
            ),
            "not an OPW arm within the tolerance",
        ),
        // Joint 2 parallel to joint 1.
        (
            text.replacen(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 1"/>"#, 1),
            "joint 2's axis is (nearly) parallel to joint 1's",
        ),
        // A prismatic joint.
        (
            text.replacen(
                r#"name="joint_a3" type="revolute""#,
                r#"name="joint_a3" type="prismatic""#,
                1,
            ),
            "joint \"joint_a3\" is Prismatic: an OPW arm has six revolute joints",
        ),
        // Five revolute joints.
        (
            text.replacen(
                r#"name="joint_a6" type="revolute""#,
                r#"name="joint_a6" type="fixed""#,
                1,
            ),
            "has 5 revolute joints, an OPW arm has 6",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"/>".to_string(),
            "URDF: cannot parse",
        ),
    ];
    for (i, (urdf, msg)) in cases.iter().enumerate() {
        let f = write(&dir, &format!("bad{i}.urdf"), urdf);
        let out = dir.join(format!("bad{i}.toml"));
        let (code, _, err) = import(&f, out.to_str().unwrap());
        assert_eq!(code, 65, "case {i}: {err}");
        assert!(err.contains(msg), "case {i}: {err}");
        assert!(!out.exists(), "case {i}: no file on rejection");
    }
}

/// A URDF of `arm` (any offsets and signs) with arbitrary link frames: each joint frame
/// at a random point of its line with a random orientation, the axis written in it with
/// the sign correction; the zero configuration is joint values 0. Built here from the
/// arm's model lines moved by screw motions (product of exponentials).
fn random_urdf(arm: &OpwArm<f64>, rng: &mut Rng) -> String {
    let screw = |u: Vector3<f64>, p: Vector3<f64>, a: f64| {
        let r = UnitQuaternion::from_scaled_axis(u * a);
        Isometry3::from_parts(Translation3::from(p - r * p), r)
    };
    let q: [f64; 6] = core::array::from_fn(|i| -arm.offsets()[i]);
    let mut g = Isometry3::identity();
    let mut parent = Isometry3::identity();
    let mut s = String::from("<robot name=\"generated\">\n  <link name=\"base_link\"/>\n");
    let fmt = |x: &Isometry3<f64>| {
        let t = x.translation.vector;
        let (r, p, y) = x.rotation.euler_angles();
        format!(
            "<origin xyz=\"{:?} {:?} {:?}\" rpy=\"{r:?} {p:?} {y:?}\"/>",
            t.x, t.y, t.z
        )
    };
    for (i, l) in arm.joint_lines().iter().enumerate() {
        let u = Vector3::from(l.direction());
        let p = Vector3::from(l.closest_point());
        let (uw, pw) = (g.rotation * u, g * hmd_runtime::nalgebra::Point3::from(p));
        let rot = UnitQuaternion::from_euler_angles(
            rng.uniform(-PI, PI),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-PI, PI),
        );
        let origin = pw.coords + uw * rng.uniform(-0.3, 0.3);
        let frame = Isometry3::from_parts(Translation3::from(origin), rot);
        let axis = rot.inverse() * (uw * f64::from(arm.sign_corrections()[i] as i8));
        let parent_name = if i == 0 {
            "base_link".to_string()
        } else {
            format!("link_{i}")
        };
        s.push_str(&format!(
            "  <link name=\"link_{}\"/>\n  <joint name=\"j{}\" type=\"revolute\">\n    {}\n    \
             <parent link=\"{parent_name}\"/>\n    <child link=\"link_{}\"/>\n    \
             <axis xyz=\"{:?} {:?} {:?}\"/>\n    <limit lower=\"-3.2\" upper=\"3.2\" effort=\"0\" velocity=\"1\"/>\n  </joint>\n",
            i + 1,
            i + 1,
            fmt(&(parent.inverse() * frame)),
            i + 1,
            axis.x,
            axis.y,
            axis.z
        ));
        parent = frame;
        g *= screw(u, p, q[i]);
    }
    let pr = arm.parameters();
    let tool = g * Isometry3::translation(pr.a1 + pr.a2, pr.b, pr.c1 + pr.c2 + pr.c3 + pr.c4);
    s.push_str(&format!(
        "  <link name=\"tool0\"/>\n  <joint name=\"tool\" type=\"fixed\">\n    {}\n    \
         <parent link=\"link_6\"/>\n    <child link=\"tool0\"/>\n  </joint>\n</robot>\n",
        fmt(&(parent.inverse() * tool))
    ));
    s
}

#[test]
fn import_urdf_recovers_published_arms_from_arbitrary_frames() {
    let mut rng = Rng(2024);
    for (file, published) in shipped() {
        for case in 0..6 {
            // The published lengths with arbitrary offsets and signs (another zero
            // configuration and other axis directions in the URDF).
            let offsets: [f64; 6] = core::array::from_fn(|_| rng.uniform(-PI, PI));
            let signs: [i8; 6] =
                core::array::from_fn(|_| if rng.uniform(0.0, 1.0) < 0.5 { -1 } else { 1 });
            let arm = OpwArm::new(*published.parameters(), offsets, signs).unwrap();
            let text = random_urdf(&arm, &mut rng);
            let what = format!("{file} case {case}");
            let imp = hmd::files::import_urdf(&text, "gen.urdf", None, None)
                .unwrap_or_else(|e| panic!("{what}: {e}\n{text}"));
            assert!(imp.residual.is_exact(), "{what}: {:?}", imp.residual);
            let fitted = imp.robot.arm().unwrap();
            // FK in the URDF's joint values: fitted arm = the arm = the URDF's transforms.
            let urdf = urdf_rs::read_from_string(&text).unwrap();
            let (dp, dr) = fk_difference(&fitted, &urdf, 50);
            assert!(dp < 1e-12 && dr < 1e-12, "{what}: {dp} {dr}");
            for _ in 0..20 {
                let q: [f64; 6] = core::array::from_fn(|_| rng.uniform(-PI, PI));
                let a = fitted.forward(&q.map(Hmd::<f64, 1>::constant));
                let b = arm.forward(&q.map(Hmd::<f64, 1>::constant));
                let e = residual(a.tensor(), b.tensor());
                assert!(e < 1e-12, "{what}: {e}");
            }
        }
    }
}
