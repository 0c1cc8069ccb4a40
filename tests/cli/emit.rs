//! `hmd emit-c`, `hmd emit-rust` and `hmd stats` on the example robots.

use crate::common::{hmd, scratch};

#[test]
fn emit_c_writes_a_header_for_the_robot() {
    let dir = scratch("emit_c");
    let out = dir.join("arm_ik.h");
    let o = out.to_str().unwrap();
    let (code, _, err) = hmd(&[
        "emit-c",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "2",
        "--prefix",
        "arm",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{err}");
    let h = std::fs::read_to_string(&out).unwrap();
    assert!(h.contains("do not edit"));
    assert!(h.contains("paper_arm"));
    assert!(h.contains("arm_ik(") && h.contains("arm_fk("));
    assert!(
        h.contains("#define ARM_ORDER 2"),
        "{}",
        &h[..h.len().min(2000)]
    );
    // The same to stdout.
    let (code, stdout, _) = hmd(&[
        "emit-c",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "2",
        "--prefix",
        "arm",
    ]);
    assert_eq!(code, 0);
    assert_eq!(stdout, h);
}

#[test]
fn emit_rust_and_stats() {
    let (code, src, err) = hmd(&[
        "emit-rust",
        "--robot",
        "examples/skew_arm.toml",
        "--order",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(src.contains("fn ik_flat") && src.contains("fn fk_flat"));
    assert!(src.contains("skew_arm"));
    // The lanes: by default in optimized builds only; --lanes-in-debug in every build;
    // --no-lanes none.
    let lanes_cfg = |src: &str| {
        let at = src.find("fn __ik_block8").expect("the 8-lane block");
        let head = &src[..at];
        let cfg = &head[head.rfind("#[cfg(").expect("a cfg on the block")..];
        cfg.split(']').next().unwrap().replace(' ', "")
    };
    assert_eq!(
        lanes_cfg(&src),
        "#[cfg(all(target_arch=\"x86_64\",not(debug_assertions)))"
    );
    let args = [
        "emit-rust",
        "--robot",
        "examples/skew_arm.toml",
        "--order",
        "1",
    ];
    let (code, in_debug, err) = hmd(&[&args[..], &["--lanes-in-debug"]].concat());
    assert_eq!(code, 0, "{err}");
    assert_eq!(lanes_cfg(&in_debug), "#[cfg(target_arch=\"x86_64\")");
    let (code, none, err) = hmd(&[&args[..], &["--no-lanes"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(none.contains("fn ik_many") && !none.contains("__ik_block8"));
    let (code, _, err) = hmd(&[&args[..], &["--no-lanes", "--lanes-in-debug"]].concat());
    assert_eq!(code, 64, "conflicting flags are a usage error: {err}");
    let (code, out, err) = hmd(&[
        "stats",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("order 1") && out.contains("ik"), "{out}");
    // With the running-bound kernel's counts, which exceed the plain inverse's.
    let total = |line: &str| -> usize {
        let t = line.split("total ").nth(1).unwrap();
        t.split(':').next().unwrap().parse().unwrap()
    };
    let lines: Vec<&str> = out.lines().collect();
    let ik = lines
        .iter()
        .find(|l| l.starts_with("ik, emitted (constant"))
        .unwrap();
    let at = lines
        .iter()
        .position(|l| l.starts_with("ik_tracked"))
        .unwrap();
    assert!(lines[at + 1].contains("(constant axes)"), "{out}");
    assert!(total(lines[at + 1]) > 3 * total(ik), "{out}");
}

#[test]
fn emit_errors() {
    let (code, _, err) = hmd(&[
        "emit-c",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "11",
        "--prefix",
        "arm",
    ]);
    // A usage error (exit 64, clap's range check), distinct from bad input (65).
    assert_eq!(code, 64);
    assert!(err.contains("11") && err.contains("--order"), "{err}");
    let (code, _, err) = hmd(&[
        "emit-c",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "1",
        "--prefix",
        "3bad name",
    ]);
    assert_eq!(code, 64);
    assert!(err.contains("3bad name"), "{err}");
    let (code, _, err) = hmd(&[
        "emit-rust",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "1",
        "--out",
        "/nonexistent/dir/k.rs",
    ]);
    // An output that cannot be written: exit 1.
    assert_eq!(code, 1);
    assert!(err.contains("/nonexistent/dir/k.rs"), "{err}");
}

#[test]
fn bad_prefixes_say_what_is_wrong_and_what_a_prefix_is() {
    // Each refused prefix: exit 64, its own reason, and the rule (the old message for
    // `1arm` said a prefix may begin with `_`, which is refused; `arm_` gave `arm__ik`).
    let rule = "a prefix is lower-case ASCII letters, digits and `_`, begins with a letter";
    for (prefix, reason) in [
        ("_x", "it begins with `_`: the macros and include guard are the prefix in upper case (_X_ORDER)"),
        ("1arm", "it begins with a digit"),
        ("arm_", "it ends with `_`: the names join it with `_` (arm__ik)"),
        ("a__b", "it holds `__`"),
        ("a-b", "it holds '-'"),
        ("Arm", "it must be lower case"),
        ("", "it is empty"),
    ] {
        let (code, h, err) = hmd(&[
            "emit-c",
            "--robot",
            "examples/paper_arm.toml",
            "--order",
            "0",
            "--prefix",
            prefix,
        ]);
        assert_eq!(code, 64, "{prefix}: {err}");
        assert!(h.is_empty());
        assert!(
            err.contains(&format!("--prefix `{prefix}`: {reason}")) && err.contains(rule),
            "{prefix}: {err}"
        );
        assert!(!err.contains("letter or `_`"), "{prefix}: {err}");
    }
}

#[test]
fn emit_c_rejects_a_robot_name_that_is_no_prefix() {
    let dir = scratch("emit_c_bad_name");
    let text = std::fs::read_to_string("examples/paper_arm.toml").unwrap();
    let robot = dir.join("arm.toml");
    std::fs::write(
        &robot,
        text.replace("name = \"paper_arm\"", "name = \"my arm */\""),
    )
    .unwrap();
    let r = robot.to_str().unwrap();
    let (code, _, err) = hmd(&["emit-c", "--robot", r, "--order", "1"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("--prefix") && err.contains("my arm */"),
        "{err}"
    );
    // With a prefix the name only reaches the (comment-safe) banner.
    let (code, h, err) = hmd(&["emit-c", "--robot", r, "--order", "1", "--prefix", "arm"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        h.contains(" * robot: my arm \\u{2a}\\u{2f}\n"),
        "{}",
        &h[..400]
    );
}

#[test]
fn emit_single_precision() {
    let (code, h, err) = hmd(&[
        "emit-c",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "1",
        "--prefix",
        "arm",
        "--scalar",
        "float",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(h.contains("#define ARM_SCALAR float"));
    assert!(h.contains("const float *ARM_RESTRICT target"));
    assert!(h.contains("sqrtf(") && h.contains("atan2f("));
    assert!(!hmd_test_kit::calls_c_function(&h, "sqrt") && !h.contains("const double"));
    let (code, r, err) = hmd(&[
        "emit-rust",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "1",
        "--scalar",
        "f32",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(r.contains("target: &[f32; 36]") && r.contains("f32::sqrt("));
    assert!(!r.contains("f64"), "an f64 in the f32 kernels");
    // Not a floating-point type the kernels support: clap names the choices.
    let (code, _, err) = hmd(&[
        "emit-c",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "1",
        "--scalar",
        "half",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("double") && err.contains("float"), "{err}");
}

/// `hmd emit-c` on an OPW robot file (the KUKA KR6 R700 sixx, lengths in mm): the header,
/// with constant and with runtime parameters, compiles as C99 with -Werror and its
/// kernels equal `OpwArm::inverse` / `forward_tensor` of the arm the file describes on
/// targets of random joints (orders 1 and 3), status words identical.
#[test]
fn emit_c_for_an_opw_robot_equals_the_runtime() {
    use hmd::files::OpwRobot;
    use hmd_runtime::Hmd;
    let robot = OpwRobot::from_file("examples/kuka_kr6_r700_sixx.toml").unwrap();
    let arm = robot.arm().unwrap();
    let dir = scratch("emit_c_opw");
    let mut rng = hmd_test_kit::Rng::new(7);
    for (order, runtime) in [(1usize, false), (1, true), (3, false), (3, true)] {
        let k = order + 1;
        let tag = format!("o{order}{}", if runtime { "r" } else { "c" });
        let header = dir.join(format!("{tag}.h"));
        let mut args = vec![
            "emit-c".to_string(),
            "--robot".into(),
            "examples/kuka_kr6_r700_sixx.toml".into(),
            "--order".into(),
            order.to_string(),
            "--prefix".into(),
            "kr6".into(),
            "--out".into(),
            header.to_str().unwrap().into(),
        ];
        if runtime {
            args.push("--runtime-params".into());
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = hmd(&args);
        assert_eq!(code, 0, "{err}");
        let h = std::fs::read_to_string(&header).unwrap();
        assert!(h.contains("8 branches") || h.contains("branch(8)"), "{tag}");
        assert!(
            h.contains(&format!("#define KR6_JOINTS_LEN {}", 48 * k)),
            "{tag}"
        );
        assert!(h.contains("#define KR6_STATUS_LEN 8"), "{tag}");
        assert_eq!(h.contains("KR6_PARAMS_LEN 19"), runtime, "{tag}");
        let (p, pdecl) = if runtime {
            ("params, ", "static double params[19];")
        } else {
            ("", "")
        };
        let driver = format!(
            "#include <stdio.h>\n#define KR6_IMPLEMENTATION\n#include \"{tag}.h\"\n{pdecl}\n\
             int main(void) {{\n  static double target[KR6_TARGET_LEN], joints[KR6_JOINTS_LEN];\n  \
             uint32_t status[KR6_STATUS_LEN]; int i;\n{}\
             for (i = 0; i < KR6_TARGET_LEN; i++) if (scanf(\"%lf\", &target[i]) != 1) return 1;\n  \
             kr6_ik({p}target, joints, status);\n  \
             for (i = 0; i < KR6_JOINTS_LEN; i++) printf(\"%.17g\\n\", joints[i]);\n  \
             for (i = 0; i < KR6_STATUS_LEN; i++) printf(\"%u\\n\", (unsigned)status[i]);\n  return 0;\n}}\n",
            if runtime {
                "  for (i = 0; i < 19; i++) if (scanf(\"%lf\", &params[i]) != 1) return 1;\n  "
            } else {
                "  "
            }
        );
        let c = dir.join(format!("{tag}.c"));
        let exe = dir.join(&tag);
        std::fs::write(&c, driver).unwrap();
        // Single calls only: without the SIMD lanes and the dispatch copies (most of the
        // compile time; codegen/tests/opw_kernels.rs and c_header_modes.rs build those).
        let out = std::process::Command::new("cc")
            .args([
                "-std=c99",
                "-O1",
                "-Wall",
                "-Wextra",
                "-Wpedantic",
                "-Werror",
                "-DKR6_NO_LANES",
                "-DKR6_NO_DISPATCH",
                "-I",
            ])
            .arg(&dir)
            .arg(&c)
            .arg("-o")
            .arg(&exe)
            .arg("-lm")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        for case in 0..3 {
            macro_rules! reference {
                ($k:literal) => {{
                    let q: [Hmd<f64, $k>; 6] = core::array::from_fn(|_| {
                        let re = core::array::from_fn(|c| {
                            if c == 0 {
                                rng.uniform(-2.5, 2.5)
                            } else {
                                rng.uniform(-0.5, 0.5)
                            }
                        });
                        Hmd::from_coefficients(re, [0.0; $k])
                    });
                    let target = arm.forward(&q);
                    let sol = arm.inverse(&target);
                    let flat: Vec<f64> = target
                        .tensor()
                        .0
                        .iter()
                        .flatten()
                        .flat_map(|h| h.re.c.into_iter().chain(h.du.c))
                        .collect();
                    let joints: Vec<f64> = sol
                        .branches
                        .iter()
                        .flat_map(|b| b.joints.iter().flat_map(|j| j.re.c))
                        .collect();
                    let status: Vec<u32> = sol.branches.iter().map(|b| b.status.0).collect();
                    (flat, joints, status)
                }};
            }
            let (target, want, want_status) = if order == 1 {
                reference!(2)
            } else {
                reference!(4)
            };
            let mut input = String::new();
            if runtime {
                for x in hmd_codegen::opw_params_flat(&arm) {
                    input.push_str(&format!("{x:?}\n"));
                }
            }
            for x in &target {
                input.push_str(&format!("{x:?}\n"));
            }
            let mut child = std::process::Command::new(&exe)
                .stdin(std::process::Stdio::piped())
                .stdout(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            std::io::Write::write_all(&mut child.stdin.take().unwrap(), input.as_bytes()).unwrap();
            let out = child.wait_with_output().unwrap();
            assert!(out.status.success());
            let text = String::from_utf8(out.stdout).unwrap();
            let vals: Vec<&str> = text.split_whitespace().collect();
            assert_eq!(vals.len(), 48 * k + 8, "{tag}");
            for (i, (g, w)) in vals.iter().zip(&want).enumerate() {
                let g: f64 = if g.contains("nan") {
                    f64::NAN
                } else {
                    g.parse().unwrap()
                };
                let tol = 4.0 * f64::EPSILON * 1f64.max(g.abs()).max(w.abs());
                let same = g == *w || (g.is_nan() && w.is_nan());
                assert!(
                    same || (g - w).abs() <= tol,
                    "{tag} case {case} joint value {i}: {g:e} vs {w:e}"
                );
            }
            let status: Vec<u32> = vals[48 * k..].iter().map(|s| s.parse().unwrap()).collect();
            assert_eq!(status, want_status, "{tag} case {case}");
        }
    }
}

#[test]
fn emit_rust_and_stats_for_an_opw_robot() {
    let (code, src, err) = hmd(&[
        "emit-rust",
        "--robot",
        "examples/kuka_kr6_r700_sixx.toml",
        "--order",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(src.contains("kuka_kr6_r700_sixx") && src.contains("OPW arm, constant"));
    assert!(
        src.contains(
            "pub fn ik_flat(target: &[f64; 54], joints: &mut [f64; 144], status: &mut [u32; 8])"
        ),
        "{}",
        &src[..src.len().min(3000)]
    );
    assert!(src.contains("pub fn fk_flat(joints: &[f64; 18], target: &mut [f64; 54])"));
    assert!(src.contains("pub fn ik_error_flat(target: &[f64; 54], error: &mut [f64; 8])"));
    assert!(src.contains("pub fn ik_many(") && src.contains("pub fn ik_error_many("));
    let (code, src, err) = hmd(&[
        "emit-rust",
        "--robot",
        "examples/kuka_kr6_r700_sixx.toml",
        "--order",
        "0",
        "--runtime-params",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        src.contains("params: &[f64; 19]"),
        "{}",
        &src[..src.len().min(3000)]
    );
    let (code, out, err) = hmd(&["stats", "--robot", "examples/kuka_kr6_r700_sixx.toml"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("runtime-parameters total") && out.contains("| 4 |"),
        "{out}"
    );
    let (code, out, err) = hmd(&[
        "stats",
        "--robot",
        "examples/kuka_kr6_r700_sixx.toml",
        "--order",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("(runtime params)") && out.contains("atan2"),
        "{out}"
    );
    // Single precision is refused for OPW arms, saying why.
    let (code, _, err) = hmd(&[
        "emit-c",
        "--robot",
        "examples/kuka_kr6_r700_sixx.toml",
        "--order",
        "1",
        "--scalar",
        "float",
    ]);
    assert_eq!(code, 64);
    assert!(
        err.contains("OPW arm") && err.contains("double precision only"),
        "{err}"
    );
}

#[test]
fn emit_c_tracked_adds_the_running_bound_kernel() {
    let args = [
        "emit-c",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "1",
    ];
    let (code, plain, err) = hmd(&args);
    assert_eq!(code, 0, "{err}");
    assert!(
        !plain.contains("paper_arm_ik_tracked("),
        "not emitted by default"
    );
    let (code, h, err) = hmd(&[&args[..], &["--tracked"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(
        h.contains("paper_arm_ik_tracked("),
        "{}",
        &h[..h.len().min(2000)]
    );
    assert!(h.contains("PAPER_ARM_ERROR_LEN"));
    // An OPW arm has one too, single call and batch.
    let (code, h, err) = hmd(&[
        "emit-c",
        "--robot",
        "examples/kuka_kr6_r700_sixx.toml",
        "--order",
        "1",
        "--tracked",
    ]);
    assert_eq!(code, 0, "{err}");
    for f in [
        "kuka_kr6_r700_sixx_ik_tracked(",
        "kuka_kr6_r700_sixx_ik_tracked_many(",
    ] {
        assert!(h.contains(f), "{f}: {}", &h[..h.len().min(2000)]);
    }
    // emit-rust too, both kinds of robot.
    for robot in [
        "examples/paper_arm.toml",
        "examples/kuka_kr6_r700_sixx.toml",
    ] {
        let args = ["emit-rust", "--robot", robot, "--order", "1", "--no-lanes"];
        let (code, plain, err) = hmd(&args);
        assert_eq!(code, 0, "{err}");
        assert!(
            !plain.contains("pub fn ik_tracked_flat"),
            "{robot}: not by default"
        );
        let (code, src, err) = hmd(&[&args[..], &["--tracked"]].concat());
        assert_eq!(code, 0, "{err}");
        for f in ["pub fn ik_tracked_flat(", "pub fn ik_tracked_many("] {
            assert!(src.contains(f), "{robot}: {f}");
        }
    }
}

/// `--out` through a symbolic link writes the file it names and keeps the link; into a
/// named pipe (as into a device) it writes, and the pipe stays a pipe.
#[cfg(unix)]
#[test]
fn out_follows_links_and_writes_into_pipes() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("emit_out_special");
    let (file, link) = (dir.join("real.h"), dir.join("link.h"));
    std::fs::write(&file, "old").unwrap();
    std::os::unix::fs::symlink(&file, &link).unwrap();
    let args = crate::common::EMIT_C_PAPER_0;
    let link_s = link.to_str().unwrap();
    let (code, _, err) = hmd(&[&args[..], &[link_s]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(
        text.contains("generated by hmd"),
        "{}",
        &text[..80.min(text.len())]
    );

    let fifo = dir.join("pipe.h");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        return; // no mkfifo here
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let (code, _, err) = hmd(&[&args[..], &[fifo.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    // Checked before joining: a pipe replaced by a file would leave the reader waiting.
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    assert!(reader.join().unwrap().contains("generated by hmd"));
}
