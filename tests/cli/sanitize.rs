//! The generated C under AddressSanitizer and UndefinedBehaviorSanitizer (issue 10, part
//! 6): headers emitted by `hmd emit-c` (both axes modes), driven by tests/sanitize/driver.c
//! on random, NaN, infinite, huge and reachable targets (each case also through `ik_many`,
//! the SIMD lanes up to the widest this CPU runs, on 1 to 9 copies in exact-size blocks);
//! and the C controller example under valgrind. CI runs orders 0 and 2; scripts/sanitize runs orders 0 to 10. Skipped,
//! with a printed note, where the C compiler has no sanitizer runtime or valgrind is absent.

use crate::common::{hmd, root, scratch};
use std::path::Path;
use std::process::Command;

const SANITIZE: &[&str] = &[
    "-std=c99",
    "-g",
    "-O0",
    "-fsanitize=address,undefined,float-cast-overflow",
    "-fno-sanitize-recover=all",
    "-Wall",
    "-Wextra",
    "-Werror",
];

fn cc() -> String {
    std::env::var("CC").unwrap_or_else(|_| "cc".into())
}

/// Whether `cc` builds and runs a sanitized program here.
fn sanitizers_work(dir: &Path) -> bool {
    let src = dir.join("probe.c");
    std::fs::write(&src, "int main(void) { return 0; }\n").unwrap();
    let exe = dir.join("probe");
    let built = Command::new(cc())
        .args(SANITIZE)
        .arg(&src)
        .arg("-o")
        .arg(&exe)
        .output()
        .is_ok_and(|o| o.status.success());
    built && Command::new(&exe).status().is_ok_and(|s| s.success())
}

/// Emits, builds and runs the driver: (cases, branches valid, valid for a target with a
/// non-finite entry).
pub fn run_driver(dir: &Path, order: usize, runtime_axes: bool, cases: u32) -> (u64, u64, u64) {
    let header = dir.join("k.h");
    let o = order.to_string();
    let h = header.to_str().unwrap();
    let mut args = vec![
        "emit-c",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        &o,
        "--prefix",
        "k",
        "--out",
        h,
    ];
    if runtime_axes {
        args.push("--runtime-axes");
    }
    let (code, _, err) = hmd(&args);
    assert_eq!(code, 0, "{err}");
    let exe = dir.join("driver");
    // The lanes this CPU runs and narrower ones: the batch here takes the widest, as in a
    // default build, while wider lanes, which it cannot run, would only double the
    // instrumented build (order 2, runtime axes: 32 s with 4 lanes, 65 s with 8 as well).
    let width = format!("-DK_LANES_WIDTH={}", hmd_test_kit::c_widest_lanes());
    let out = Command::new(cc())
        .args(SANITIZE)
        .arg(&width)
        .arg("-I")
        .arg(dir)
        .arg(root().join("tests/sanitize/driver.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "order {order} runtime_axes {runtime_axes}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new(&exe)
        .args([cases.to_string(), order.to_string()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "order {order} runtime_axes {runtime_axes}: sanitizer or check failed:\n{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let n: Vec<u64> = stdout
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    assert_eq!(n.len(), 3, "{stdout}");
    (n[0], n[1], n[2])
}

#[test]
fn generated_c_is_clean_under_address_and_undefined_sanitizers() {
    let dir = scratch("sanitize");
    if !sanitizers_work(&dir) {
        eprintln!(
            "note: {} has no ASan/UBSan runtime here: sanitizer test skipped",
            cc()
        );
        return;
    }
    for order in [0, 2] {
        for runtime_axes in [false, true] {
            let (cases, valid, nonfinite_valid) = run_driver(&dir, order, runtime_axes, 3000);
            assert_eq!(cases, 3000);
            assert!(valid > 0, "some reachable targets solve");
            // FINITE covers every target coefficient, also those constant axes fold away.
            assert_eq!(
                nonfinite_valid, 0,
                "order {order}, runtime axes {runtime_axes}: a NaN/inf target reported valid"
            );
        }
    }
}

#[test]
fn c_controller_example_is_clean_under_valgrind() {
    let valgrind = Command::new("valgrind").arg("--version").output();
    if !valgrind.is_ok_and(|o| o.status.success()) {
        eprintln!("note: valgrind is not installed: valgrind test skipped");
        return;
    }
    let dir = scratch("valgrind");
    let header = dir.join("paper_arm.h");
    let (code, _, err) = hmd(&[
        "emit-c",
        "--robot",
        "examples/paper_arm.toml",
        "--order",
        "2",
        "--prefix",
        "arm",
        "--out",
        header.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let exe = dir.join("controller");
    let out = Command::new("make")
        .arg("-C")
        .arg(root().join("examples/c-controller"))
        .arg(format!("BUILD={}", dir.display()))
        .arg(&exe)
        .output()
        .expect("make runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new("valgrind")
        .args([
            "--error-exitcode=99",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite,indirect",
            "--track-origins=yes",
            "-q",
        ])
        .arg(&exe)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "valgrind: {stderr}");
    assert!(stderr.trim().is_empty(), "valgrind reported: {stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).lines().count() > 10);
}
