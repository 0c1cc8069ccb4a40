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
    let (code, out, err) = hmd(&[
        "stats",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("order 1") && out.contains("ik"), "{out}");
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
    assert!(!h.contains("sqrt(") && !h.contains("const double"));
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
