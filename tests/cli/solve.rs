//! `hmd solve` and `hmd fk` on the example files, checked against the paper's Fig. 2 and
//! against forward kinematics recomputed here with hmd-runtime.

use crate::common::*;
use hmd_runtime::{residual, Hmd, HyperState};
use serde_json::Value;

fn solve_json(robot: &str, target: &str) -> (i32, Value) {
    let (code, out, err) = hmd(&["solve", "--robot", robot, "--target", target, "--json"]);
    assert!(code == 0 || code == 2, "exit {code}: {err}");
    (code, serde_json::from_str(&out).expect("valid JSON"))
}

fn branch_joints<const K: usize>(v: &Value, b: usize) -> [Hmd<f64, K>; 3] {
    let j = &v["branches"][b]["joints"];
    [0, 1, 2].map(|i| hmd_of::<K>(&j[i]))
}

#[test]
fn solve_paper_target_matches_fig2_and_fk() {
    let (code, v) = solve_json("examples/paper_arm.toml", "examples/paper_target.json");
    assert_eq!(code, 0);
    assert_eq!(v["order"], 3);
    assert_eq!(v["branches"].as_array().unwrap().len(), 2);
    let ex = paper_example();
    let chain = paper_chain();
    let target = paper_target();
    for b in 0..2 {
        let br = &v["branches"][b];
        assert_eq!(br["status"], 15);
        assert_eq!(br["valid"], true);
        assert!(br["fk_residual"].as_f64().unwrap() < 1e-11);
        let got = branch_joints::<4>(&v, b);
        let fig2 = [0, 1, 2].map(|j| hmd_of::<4>(&ex["solutions_as_printed_in_fig2"][b][j]));
        let d = joints_distance(&got, &fig2);
        assert!(d < 1e-8, "branch {b} differs from Fig. 2 by {d}");
        // Forward kinematics of the printed output, recomputed here.
        let r = residual(&chain.forward_tensor(&got), &target);
        assert!(r < 1e-11, "branch {b}: FK residual {r}");
        // The estimate is the running error bound (the sharper rule), recomputed here;
        // the conditioning estimate of the same target is larger.
        let tracked = chain.inverse_tracked_raw(&target).error[b];
        let conditioning = chain.inverse_raw(&target).error[b];
        let e = br["error_estimate"].as_f64().unwrap();
        assert!(
            (e - tracked).abs() <= 1e-12 * tracked,
            "branch {b}: {e:e} vs {tracked:e}"
        );
        assert!(e < conditioning, "branch {b}: {e:e} vs {conditioning:e}");
    }
}

#[test]
fn solve_human_output_has_tables_per_branch() {
    let (code, out, _) = hmd(&[
        "solve",
        "--robot",
        "examples/paper_arm.toml",
        "--target",
        "examples/paper_target.json",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("Branch 0 (primary solution)") && out.contains("Branch 1"));
    assert_eq!(out.matches("alpha'''").count(), 2);
    // Table 1's alpha2''' of solution 1 (paper: 25.4558).
    assert!(out.contains("25.4558"), "{out}");
}

#[test]
fn fk_then_solve_round_trip_on_the_skew_arm() {
    let dir = scratch("skew_round_trip");
    let (code, out, err) = hmd(&[
        "fk",
        "--robot",
        "examples/skew_arm.toml",
        "--joints",
        "examples/skew_joints.json",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let fk: Value = serde_json::from_str(&out).unwrap();
    // The joints of examples/skew_joints.json, and FK computed here independently.
    let jtext = std::fs::read_to_string(root().join("examples/skew_joints.json")).unwrap();
    let jv: Value = serde_json::from_str(&jtext).unwrap();
    let joints = [0, 1, 2].map(|i| hmd_of::<4>(&jv["joints"][i]));
    let chain = skew_chain();
    let expect = chain.forward_tensor(&joints);
    let mut got = expect;
    for i in 0..3 {
        for j in 0..3 {
            got.0[i][j] = hmd_of::<4>(&fk["target"][i][j]);
        }
    }
    assert!(residual(&got, &expect) < 1e-12);
    // Invariants: a_1 + Phi_1 r is the velocity of the body point at r; check with
    // the pose derivatives printed: g' = [Phi_1 R, a_1 + Phi_1 p].
    let state = HyperState::from_tensor(expect).unwrap();
    let g = state.pose_derivatives();
    let a1 = &fk["invariants"]["a"][1];
    let phi1 = &fk["invariants"]["phi"][1];
    let p = [g[0][(0, 3)], g[0][(1, 3)], g[0][(2, 3)]];
    for i in 0..3 {
        let mut v = a1[i].as_f64().unwrap();
        for (k, pk) in p.iter().enumerate() {
            v += phi1[i][k].as_f64().unwrap() * pk;
        }
        assert!(
            (v - g[1][(i, 3)]).abs() < 1e-10,
            "velocity of the tip point"
        );
    }
    // fk --json output is a valid target file: solve it and find the joints again.
    let target = dir.join("target.json");
    std::fs::write(&target, &out).unwrap();
    let (code, v) = solve_json("examples/skew_arm.toml", target.to_str().unwrap());
    assert_eq!(code, 0);
    let d: Vec<f64> = (0..2)
        .map(|b| joints_distance(&branch_joints::<4>(&v, b), &joints))
        .collect();
    assert!(d[0].min(d[1]) < 1e-8, "{d:?}");
    for b in 0..2 {
        let r = residual(&chain.forward_tensor(&branch_joints::<4>(&v, b)), &expect);
        assert!(r < 1e-9, "branch {b}: {r}");
    }
}

#[test]
fn solve_pose_derivatives_target() {
    // A target given as g, g', g'' (order 2), built here from FK of chosen joints (alpha2 = 0.7:
    // well conditioned; at 1.3 the skew arm is near d = 0 and the status says not valid).
    let chain = skew_chain();
    let joints = [
        Hmd::<f64, 3>::from_coefficients([0.2, 0.3, -0.1], [0.01, 0.02, 0.0]),
        Hmd::from_coefficients([0.7, -0.2, 0.05], [0.0, 0.01, -0.01]),
        Hmd::from_coefficients([-0.5, 0.4, 0.1], [0.03, 0.0, 0.02]),
    ];
    let state = chain.forward(&joints);
    let g = state.pose_derivatives();
    let mats: Vec<Vec<Vec<f64>>> = g
        .iter()
        .map(|m| {
            (0..4)
                .map(|i| (0..4).map(|j| m[(i, j)]).collect())
                .collect()
        })
        .collect();
    let dir = scratch("pose_derivatives");
    let file = dir.join("pose.json");
    std::fs::write(
        &file,
        serde_json::json!({ "pose_derivatives": mats }).to_string(),
    )
    .unwrap();
    let (code, v) = solve_json("examples/skew_arm.toml", file.to_str().unwrap());
    assert_eq!(code, 0);
    assert_eq!(v["order"], 2);
    let d: Vec<f64> = (0..2)
        .map(|b| joints_distance(&branch_joints::<3>(&v, b), &joints))
        .collect();
    assert!(d[0].min(d[1]) < 1e-8, "{d:?}");
}

#[test]
fn unreachable_target_exits_2_with_status() {
    // Rotation by pi about z: c = u1 R u3 - (u1.u2)(u2.u3) = 1.06 for the paper arm, and
    // c^2 = 1.125 > a^2 + b^2 = |u2 x u1|^2 |u2 x u3|^2 = 0.375: unreachable (21).
    let dir = scratch("unreachable");
    let file = dir.join("t.json");
    let h = |x: f64| serde_json::json!({"re": [x], "du": [0.0]});
    let t = serde_json::json!({"target": [[h(-1.0), h(0.0), h(0.0)], [h(0.0), h(-1.0), h(0.0)], [h(0.0), h(0.0), h(1.0)]]});
    std::fs::write(&file, t.to_string()).unwrap();
    let (code, v) = solve_json("examples/paper_arm.toml", file.to_str().unwrap());
    assert_eq!(code, 2);
    for b in 0..2 {
        assert_eq!(v["branches"][b]["valid"], false);
        assert_eq!(v["branches"][b]["status"].as_u64().unwrap() & 1, 0);
    }
    let (code, _, err) = hmd(&[
        "solve",
        "--robot",
        "examples/paper_arm.toml",
        "--target",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("no valid branch"), "{err}");
}

#[test]
fn input_errors_name_file_and_place() {
    let dir = scratch("input_errors");
    let w = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let arm = std::fs::read_to_string(root().join("examples/paper_arm.toml")).unwrap();
    // ERRATA 1's printed moment of u2.
    let bad = w(
        "bad_moment.toml",
        &arm.replace(
            "[0.353553390593274, 0.0, -0.353553390593274]",
            "[0.353553390593274, 0.0, 0.353553390593274]",
        ),
    );
    let (code, _, err) = hmd(&[
        "solve",
        "--robot",
        &bad,
        "--target",
        "examples/paper_target.json",
    ]);
    assert_eq!(code, 65);
    assert!(
        err.contains(&format!("{bad}:")) && err.contains("joint 2: moment"),
        "{err}"
    );
    // TOML syntax error: file, line and column.
    let syn = w(
        "syntax.toml",
        &arm.replace("name = \"paper_arm\"", "name = paper_arm"),
    );
    let (code, _, err) = hmd(&["check", "--robot", &syn]);
    assert_eq!(code, 65);
    assert!(
        err.contains(&format!("{syn}:4:8: TOML syntax error")),
        "{err}"
    );
    // JSON syntax error in a target.
    let tj = w("t.json", "{\"target\": [[{\"re\": [1], \"du\": [0]},]]}");
    let (code, _, err) = hmd(&[
        "solve",
        "--robot",
        "examples/paper_arm.toml",
        "--target",
        &tj,
    ]);
    assert_eq!(code, 65);
    assert!(
        err.contains(&format!("{tj}:1:")) && err.contains("JSON syntax error"),
        "{err}"
    );
    // A joints file with unequal orders names the joint.
    let jj = w(
        "j.json",
        r#"{"joints": [{"re": [0, 1], "du": [0, 0]}, {"re": [0, 1], "du": [0, 0]}, {"re": [0], "du": [0]}]}"#,
    );
    let (code, _, err) = hmd(&["fk", "--robot", "examples/paper_arm.toml", "--joints", &jj]);
    assert_eq!(code, 65);
    assert!(err.contains(&format!("{jj}: joint 3:")), "{err}");
    // Order 11 is out of range.
    let z = vec![0.0; 12];
    let h = serde_json::json!({"re": z, "du": z});
    let t11 = w(
        "t11.json",
        &serde_json::json!({"target": [[h, h, h], [h, h, h], [h, h, h]]}).to_string(),
    );
    let (code, _, err) = hmd(&[
        "solve",
        "--robot",
        "examples/paper_arm.toml",
        "--target",
        &t11,
    ]);
    assert_eq!(code, 65);
    assert!(
        err.contains("order 11") && err.contains("target[0][0]"),
        "{err}"
    );
    // A non-orthogonal target.
    let text = std::fs::read_to_string(root().join("examples/paper_target.json")).unwrap();
    let skew = w(
        "skewed.json",
        &text.replacen(
            "{\"re\": [1.0, 0.0, 0.0, 0.0]",
            "{\"re\": [1.5, 0.0, 0.0, 0.0]",
            1,
        ),
    );
    let (code, _, err) = hmd(&[
        "solve",
        "--robot",
        "examples/paper_arm.toml",
        "--target",
        &skew,
    ]);
    assert_eq!(code, 65);
    assert!(
        err.contains(&format!("{skew}: target: target is not orthogonal")),
        "{err}"
    );
    // A missing file.
    let (code, _, err) = hmd(&[
        "fk",
        "--robot",
        "examples/paper_arm.toml",
        "--joints",
        "/nonexistent/j.json",
    ]);
    assert_eq!(code, 65);
    assert!(
        err.contains("/nonexistent/j.json: cannot read the file"),
        "{err}"
    );
}

#[test]
fn no_panic_on_garbage() {
    let dir = scratch("garbage");
    let inputs: [&[u8]; 8] = [
        b"",
        b"\xff\xfe\x00garbage",
        b"[[joint]]\ndirection = [1e400, 0, 0]\n",
        b"name = 1\n",
        b"{\"target\": 5}",
        b"{\"joints\": [{\"re\": [1e308], \"du\": [1e308]}, {\"re\": [1e308], \"du\": [-1e308]}, {\"re\": [0], \"du\": [0]}]}",
        b"{\"target\": [[{\"re\": [1e300], \"du\": [1e300]}, {\"re\": [0], \"du\": [0]}, {\"re\": [0], \"du\": [0]}], [{\"re\": [0], \"du\": [0]}, {\"re\": [1], \"du\": [0]}, {\"re\": [0], \"du\": [0]}], [{\"re\": [0], \"du\": [0]}, {\"re\": [0], \"du\": [0]}, {\"re\": [1], \"du\": [0]}]]}",
        b"{\"pose_derivatives\": [[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], [[0,0,0,0]]]}",
    ];
    for (i, bytes) in inputs.iter().enumerate() {
        let p = dir.join(format!("in{i}"));
        std::fs::write(&p, bytes).unwrap();
        let p = p.to_str().unwrap();
        for args in [
            vec!["check", "--robot", p],
            vec!["solve", "--robot", "examples/paper_arm.toml", "--target", p],
            vec!["fk", "--robot", "examples/paper_arm.toml", "--joints", p],
            vec![
                "trajectory",
                "--robot",
                "examples/paper_arm.toml",
                "--path",
                p,
                "--samples",
                "3",
                "--out",
                dir.to_str().unwrap(),
            ],
        ] {
            let (code, _, err) = hmd(&args);
            // hmd() asserts there is no panic; the exit code says what happened.
            assert!(
                code == 0 || code == 65 || code == 2,
                "{args:?}: {code} {err}"
            );
            if code == 65 {
                assert!(err.starts_with("hmd: error: "), "{err}");
            }
        }
    }
}

#[test]
fn fk_of_the_printed_fig2_joints_is_the_paper_target() {
    let (code, out, err) = hmd(&[
        "fk",
        "--robot",
        "examples/paper_arm.toml",
        "--joints",
        "examples/paper_joints.json",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["order"], 3);
    let mut got = paper_target();
    for i in 0..3 {
        for j in 0..3 {
            got.0[i][j] = hmd_of::<4>(&v["target"][i][j]);
        }
    }
    // Fig. 2 prints 9 decimals; FK of those digits is the Fig. 1 target to ~1e-7.
    let r = residual(&got, &paper_target());
    assert!(r < 1e-6, "{r}");
    // Human output: the tensor, the pose derivatives and the invariants up to order 3.
    let (code, out, _) = hmd(&[
        "fk",
        "--robot",
        "examples/paper_arm.toml",
        "--joints",
        "examples/paper_joints.json",
    ]);
    assert_eq!(code, 0);
    for s in ["R[3][3] = ", "g''':", "a_1 = ", "Phi_3 = "] {
        assert!(out.contains(s), "{s} in {out}");
    }
}

#[test]
fn fk_refuses_a_result_that_is_not_finite() {
    // Joint coefficients of 1e100 (within the files' rule) overflow in the products of the
    // forward kinematics: --json wrote `null` there (serde_json's form of NaN and inf), a
    // silent wrong number in a target file; the text printed NaN among 300-digit numbers.
    // Now an error naming the first entry, as --json would name it, in both forms.
    let dir = scratch("fk_not_finite");
    let h = r#"{"re": [0.1, 1e100, 1e100, 1e100], "du": [1e100, 1e100, 1e100, 1e100]}"#;
    let joints = dir.join("huge.json");
    std::fs::write(&joints, format!("{{\"joints\": [{h}, {h}, {h}]}}")).unwrap();
    let j = joints.to_str().unwrap();
    for json in [true, false] {
        let mut args = vec!["fk", "--robot", "examples/paper_arm.toml", "--joints", j];
        if json {
            args.push("--json");
        }
        let (code, out, err) = hmd(&args);
        assert_eq!(code, 65, "{err}");
        assert!(!out.contains("null") && !out.contains("NaN"), "{out}");
        assert!(
            err.contains(&format!(
                "{j}: the forward kinematics is not finite: target[0][0].du[3] is NaN"
            )),
            "{err}"
        );
    }
    // The same for an OPW arm (six joints, du zero).
    let h = r#"{"re": [0.1, 1e100, 1e100, 1e100, 1e100], "du": [0, 0, 0, 0, 0]}"#;
    let six = [h; 6].join(", ");
    std::fs::write(&joints, format!("{{\"joints\": [{six}]}}")).unwrap();
    let (code, out, err) = hmd(&[
        "fk",
        "--robot",
        "examples/kuka_kr6_r700_sixx.toml",
        "--joints",
        j,
        "--json",
    ]);
    assert_eq!(code, 65, "{err}");
    assert!(!out.contains("null"), "{out}");
    assert!(
        err.contains("the forward kinematics is not finite: target[0][0].re[4] is NaN"),
        "{err}"
    );
}
