//! examples/c-controller builds with its Makefile (header emitted by the codegen library)
//! and prints the joint rates the runtime computes for the same sampled trajectory.

// The runtime references of the compiler's own tests (dynamic order over const K).
#[path = "../codegen/tests/common/mod.rs"]
mod common;
use common::*;
use hmd_codegen::{write_c_header, Axes};
use std::process::Command;

#[test]
fn c_controller_example_builds_runs_and_matches_runtime() {
    let build = std::env::temp_dir().join(format!("hmd-c-controller-{}", std::process::id()));
    std::fs::create_dir_all(&build).unwrap();
    let lines = paper_lines();
    let order = 2;
    write_c_header(
        &spec(order, Axes::Constant(lines)),
        "arm",
        &build.join("paper_arm.h"),
    )
    .unwrap();
    let example = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/c-controller");
    let exe = build.join("controller");
    let out = Command::new("make")
        .arg("-C")
        .arg(&example)
        .arg(format!("BUILD={}", build.display()))
        .arg(&exe)
        .output()
        .expect("make runs");
    assert!(
        out.status.success(),
        "make failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new(&exe).output().expect("controller runs");
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();

    let k = order + 1;
    let mut ticks = 0;
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(f.len(), 10, "line {line:?}");
        let t: f64 = f[1].parse().unwrap();
        let branch: usize = f[2].parse().expect("a valid branch is followed");
        let status: u32 = f[3].parse().unwrap();
        // The same joint motion as main.c, in Taylor coefficients.
        let series = |a0: f64, a1: f64, w: f64| -> Vec<f64> {
            let mut fact = 1.0;
            (0..k)
                .map(|i| {
                    let d = a1
                        * w.powf(i as f64)
                        * (w * t + i as f64 * std::f64::consts::FRAC_PI_2).sin();
                    if i > 0 {
                        fact *= i as f64;
                    }
                    (if i == 0 { a0 } else { 0.0 }) + d / fact
                })
                .collect()
        };
        let mut motion = Vec::new();
        for j in 0..3 {
            motion.extend(series(0.3 + 0.2 * j as f64, 0.4, 1.0 + j as f64));
            motion.extend(series(0.1 * j as f64, 0.05, 2.0));
        }
        let target = runtime_fk(&lines, order, &motion);
        let (joints, want_status) = runtime_ik(&lines, order, &target);
        assert_eq!(status, want_status[branch], "tick {}", f[0]);
        assert_eq!(status, 15, "the demo trajectory stays valid");
        for j in 0..3 {
            let h = &joints[(3 * branch + j) * 2 * k..];
            let rates = [h[1], h[k + 1]];
            // Independent reference: the rates of the motion that generated the target.
            let analytic = [
                0.4 * (1.0 + j as f64) * ((1.0 + j as f64) * t).cos(),
                0.1 * (2.0 * t).cos(),
            ];
            for ((r, a), s) in rates.iter().zip(analytic).zip(&f[4 + 2 * j..6 + 2 * j]) {
                let got: f64 = s.parse().unwrap();
                assert!(
                    (got - r).abs() <= 1e-9 * (1.0 + r.abs()),
                    "tick {}: {got} vs runtime {r}",
                    f[0]
                );
                assert!(
                    (got - a).abs() <= 1e-9,
                    "tick {}: {got} vs the motion's rate {a}",
                    f[0]
                );
            }
        }
        ticks += 1;
    }
    assert_eq!(ticks, 50);
    std::fs::remove_dir_all(&build).ok();
}

/// `make float`: the header emitted with `--scalar float`, compiled with `-Os`; the rates
/// agree with the f64 runtime and with the motion's own rates at the f32 tolerance.
#[test]
fn c_controller_float_os_matches_runtime_at_f32_tolerance() {
    let build = std::env::temp_dir().join(format!("hmd-c-controller-f32-{}", std::process::id()));
    std::fs::create_dir_all(build.join("float")).unwrap();
    let lines = paper_lines();
    let order = 2;
    let spec = hmd_codegen::KernelSpec {
        scalar: hmd_codegen::ScalarType::F32,
        ..spec(order, Axes::Constant(lines))
    };
    write_c_header(&spec, "arm", &build.join("float/paper_arm.h")).unwrap();
    let example = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/c-controller");
    let exe = build.join("float/controller");
    let out = Command::new("make")
        .arg("-C")
        .arg(&example)
        .arg(format!("BUILD={}", build.display()))
        .arg(&exe)
        .output()
        .expect("make runs");
    assert!(
        out.status.success(),
        "make failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let header = std::fs::read_to_string(build.join("float/paper_arm.h")).unwrap();
    assert!(header.contains("#define ARM_SCALAR float"));
    let out = Command::new(&exe).output().expect("controller runs");
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let k = order + 1;
    let tol = hmd_runtime::VALID_TOL_F32;
    let mut ticks = 0;
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(f.len(), 10, "line {line:?}");
        let t: f64 = f[1].parse().unwrap();
        let branch: usize = f[2].parse().expect("a valid branch is followed");
        let status: u32 = f[3].parse().unwrap();
        assert_eq!(status, 15, "the demo trajectory stays valid in f32");
        let series = |a0: f64, a1: f64, w: f64| -> Vec<f64> {
            let mut fact = 1.0;
            (0..k)
                .map(|i| {
                    let d = a1
                        * w.powf(i as f64)
                        * (w * t + i as f64 * std::f64::consts::FRAC_PI_2).sin();
                    if i > 0 {
                        fact *= i as f64;
                    }
                    (if i == 0 { a0 } else { 0.0 }) + d / fact
                })
                .collect()
        };
        let mut motion = Vec::new();
        for j in 0..3 {
            motion.extend(series(0.3 + 0.2 * j as f64, 0.4, 1.0 + j as f64));
            motion.extend(series(0.1 * j as f64, 0.05, 2.0));
        }
        let target = runtime_fk(&lines, order, &motion);
        let (joints, want_status) = runtime_ik(&lines, order, &target);
        assert_eq!(want_status[branch], 15, "tick {}", f[0]);
        for j in 0..3 {
            let h = &joints[(3 * branch + j) * 2 * k..];
            let rates = [h[1], h[k + 1]];
            let analytic = [
                0.4 * (1.0 + j as f64) * ((1.0 + j as f64) * t).cos(),
                0.1 * (2.0 * t).cos(),
            ];
            for ((r, a), s) in rates.iter().zip(analytic).zip(&f[4 + 2 * j..6 + 2 * j]) {
                let got: f64 = s.parse().unwrap();
                assert!(
                    (got - r).abs() <= tol * r.abs().max(1.0),
                    "tick {}: {got} vs f64 runtime {r}",
                    f[0]
                );
                assert!(
                    (got - a).abs() <= tol * a.abs().max(1.0),
                    "tick {}: {got} vs the motion's rate {a}",
                    f[0]
                );
            }
        }
        ticks += 1;
    }
    assert_eq!(ticks, 50);
    std::fs::remove_dir_all(&build).ok();
}
