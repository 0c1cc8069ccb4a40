//! Shared by the codegen tests: the paper's arm, valid targets, the runtime reference.
#![allow(dead_code)]

use hmd_codegen::{Axes, KernelSpec};
use hmd_runtime::{Chain3C, DualTensor, Hmd, Line};

/// The joint lines of the paper's example (Fig. 1, corrected u2).
pub fn paper_lines() -> [Line<f64>; 3] {
    let p = hmd_test_kit::paper::example();
    core::array::from_fn(|i| Line::new(p.directions[i], p.moments[i]).expect("unit line"))
}

/// The paper's order-3 target, flat (9 x 8 doubles).
pub fn paper_target_flat() -> Vec<f64> {
    hmd_test_kit::paper::example().target_flat()
}

pub use hmd_test_kit::Rng;

/// Random joint hyper-states, flat (3 x 2K).
pub fn random_joints(rng: &mut Rng, k: usize) -> Vec<f64> {
    (0..6 * k).map(|_| rng.uniform(-1.5, 1.5)).collect()
}

/// A random chain with general lines (not parallel where the theorem forbids).
pub fn random_lines(rng: &mut Rng) -> [Line<f64>; 3] {
    loop {
        let lines: [Line<f64>; 3] = core::array::from_fn(|_| {
            let d = [0; 3].map(|_| rng.uniform(-1.0, 1.0));
            let p = [0; 3].map(|_| rng.uniform(-1.0, 1.0));
            Line::through_point(d, p)
                .unwrap_or_else(|_| Line::new([1.0, 0.0, 0.0], [0.0; 3]).unwrap())
        });
        if Chain3C::new(lines).is_ok() {
            return lines;
        }
    }
}

pub fn axes_flat(lines: &[Line<f64>; 3]) -> Vec<f64> {
    lines
        .iter()
        .flat_map(|l| l.direction().into_iter().chain(l.moment()))
        .collect()
}

fn hmd<const K: usize>(flat: &[f64]) -> Hmd<f64, K> {
    let mut re = [0.0; K];
    let mut du = [0.0; K];
    re.copy_from_slice(&flat[..K]);
    du.copy_from_slice(&flat[K..2 * K]);
    Hmd::from_coefficients(re, du)
}

fn flat<const K: usize>(h: &Hmd<f64, K>, out: &mut Vec<f64>) {
    out.extend_from_slice(&h.re.c);
    out.extend_from_slice(&h.du.c);
}

/// Runtime reference: forward kinematics, flat joints (3 x 2K) -> flat target (9 x 2K).
pub fn runtime_fk(lines: &[Line<f64>; 3], order: usize, joints: &[f64]) -> Vec<f64> {
    macro_rules! go {
        ($($n:literal => $k:literal),*) => {
            match order {
                $($n => {
                    let chain = Chain3C::new(*lines).unwrap();
                    let j = [0, 1, 2].map(|i| hmd::<$k>(&joints[i * 2 * $k..]));
                    let t = chain.forward_tensor(&j);
                    let mut out = Vec::new();
                    for h in t.0.iter().flatten() {
                        flat(h, &mut out);
                    }
                    out
                })*
                _ => panic!("order {order}"),
            }
        };
    }
    go!(0 => 1, 1 => 2, 2 => 3, 3 => 4, 4 => 5, 5 => 6, 6 => 7, 7 => 8, 8 => 9, 9 => 10, 10 => 11)
}

/// Runtime reference: `Chain3C::<f64>::inverse_kernel`, flat target -> (joints 2 x 3 x 2K, status).
pub fn runtime_ik(lines: &[Line<f64>; 3], order: usize, target: &[f64]) -> (Vec<f64>, [u32; 2]) {
    macro_rules! go {
        ($($n:literal => $k:literal),*) => {
            match order {
                $($n => {
                    let chain = Chain3C::new(*lines).unwrap();
                    let t = DualTensor::<f64, $k>::from_flat(target).unwrap();
                    let (j, s) = chain.inverse_kernel(&t);
                    let mut out = Vec::new();
                    for b in &j {
                        for h in b {
                            flat(h, &mut out);
                        }
                    }
                    (out, s)
                })*
                _ => panic!("order {order}"),
            }
        };
    }
    go!(0 => 1, 1 => 2, 2 => 3, 3 => 4, 4 => 5, 5 => 6, 6 => 7, 7 => 8, 8 => 9, 9 => 10, 10 => 11)
}

/// `|a - b| <= tol max(1, |a|, |b|)` element-wise (NaN equals NaN); panics with the index.
///
/// Angles are compared as they are, not modulo 2 pi: the generator folds `x * 0` to `+0`,
/// which could in principle turn atan2's -pi into pi for a target with an exact signed
/// zero; none of the cases here does, and a failure there would be worth a look.
pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64, _k: usize) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
        let scale = 1.0f64.max(g.abs()).max(w.abs());
        let diff = (g - w).abs();
        let ok = diff <= tol * scale || (g.is_nan() && w.is_nan()) || g == w;
        assert!(
            ok,
            "{what}: element {i}: got {g:e}, want {w:e} (diff {diff:e})"
        );
    }
}

pub fn spec(order: usize, axes: Axes) -> KernelSpec {
    KernelSpec {
        name: "paper_arm".into(),
        order,
        axes,
        scalar: hmd_codegen::ScalarType::F64,
    }
}

/// Raw axes sets (18 coordinates) for the axis-condition checks: valid, parallel,
/// antiparallel, non-unit, non-orthogonal moment, NaN, zero.
pub fn axes_cases(rng: &mut Rng) -> Vec<[f64; 18]> {
    let mut out = Vec::new();
    for _ in 0..4 {
        out.push(axes_flat(&random_lines(rng)).try_into().unwrap());
    }
    let base: [f64; 18] = axes_flat(&paper_lines()).try_into().unwrap();
    let mut parallel12 = base;
    parallel12.copy_within(0..6, 6);
    out.push(parallel12);
    let mut anti23 = base;
    for i in 0..6 {
        anti23[12 + i] = -base[6 + i];
    }
    out.push(anti23);
    let mut long = base;
    for x in &mut long[0..3] {
        *x *= 2.0;
    }
    out.push(long);
    let mut skew_moment = base;
    skew_moment[15] += 0.5; // u3 . m3 != 0
    out.push(skew_moment);
    let mut nan = base;
    nan[7] = f64::NAN;
    out.push(nan);
    let mut nan_moment = base;
    nan_moment[4] = f64::NAN;
    out.push(nan_moment);
    out.push([0.0; 18]);
    out
}

/// Checks flags of the generated axis check against `Chain3C::new` (which reports the
/// first failing condition only).
pub fn assert_axes_flags(axes: &[f64; 18], flags: u32) {
    use hmd_runtime::ChainError;
    let lines: [Line<f64>; 3] = core::array::from_fn(|i| {
        let a = &axes[6 * i..6 * i + 6];
        Line::new_unchecked([a[0], a[1], a[2]], [a[3], a[4], a[5]])
    });
    match Chain3C::new(lines) {
        Ok(_) => assert_eq!(flags, 7, "{axes:?}"),
        Err(ChainError::NotUnitLine { .. }) => assert_eq!(flags & 1, 0, "{axes:?}: flags {flags}"),
        Err(ChainError::ParallelAxes {
            first: 1,
            second: 2,
            ..
        }) => {
            assert_eq!(flags & 3, 1, "{axes:?}: flags {flags}")
        }
        Err(ChainError::ParallelAxes { .. }) => assert_eq!(flags & 7, 3, "{axes:?}: flags {flags}"),
    }
}

/// The KUKA KR6 R700 sixx of `examples/kuka_kr6_r700_sixx.toml`, in metres.
pub fn kuka_opw() -> hmd_runtime::OpwArm<f64> {
    hmd_runtime::OpwArm::new(
        hmd_runtime::OpwParameters {
            a1: 0.025,
            a2: -0.035,
            b: 0.0,
            c1: 0.400,
            c2: 0.315,
            c3: 0.365,
            c4: 0.080,
        },
        [0.0, -core::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        [-1, 1, 1, -1, 1, -1],
    )
    .expect("the published parameters make an OPW arm")
}

/// The aarch64 cross compiler and the emulator that runs its static programs
/// (`aarch64-linux-gnu-gcc`, `qemu-aarch64`), if both are installed and a trivial C program
/// links and runs with them; otherwise `None`, after saying what is missing.
pub fn aarch64_tools() -> Option<(&'static str, &'static str)> {
    use std::process::Command;
    let (cc, qemu) = ("aarch64-linux-gnu-gcc", "qemu-aarch64");
    for tool in [cc, qemu] {
        if Command::new(tool).arg("--version").output().is_err() {
            eprintln!("{tool} not installed: nothing is run on aarch64");
            return None;
        }
    }
    let dir = std::env::temp_dir().join(format!("hmd-aarch64-probe-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let src = dir.join("probe.c");
    std::fs::write(&src, "int main(void) { return 0; }\n").ok()?;
    let exe = dir.join("probe");
    let linked = Command::new(cc)
        .arg("-static")
        .arg(&src)
        .arg("-o")
        .arg(&exe)
        .status()
        .is_ok_and(|s| s.success());
    let ran = linked
        && Command::new(qemu)
            .arg(&exe)
            .status()
            .is_ok_and(|s| s.success());
    std::fs::remove_dir_all(&dir).ok();
    if !ran {
        eprintln!(
            "{cc} cannot link a static program (libc6-dev-arm64-cross missing?) or {qemu} cannot run it: nothing is run on aarch64"
        );
        return None;
    }
    Some((cc, qemu))
}

/// The flags of the tests' strict C99 compiles.
pub const STRICT_C99: [&str; 6] = [
    "-std=c99",
    "-O2",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Werror",
];

/// Compiles the C program `main` (which includes `kernel.h`, written to `dir` before)
/// with `cc -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror`, runs it with `input` on
/// stdin and returns its standard output.
pub fn run_c_driver(dir: &std::path::Path, main: &str, input: &str) -> String {
    std::fs::write(dir.join("main.c"), main).unwrap();
    let exe = dir.join("driver");
    let out = std::process::Command::new("cc")
        .args(STRICT_C99)
        .arg("-I")
        .arg(dir)
        .arg(dir.join("main.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm")
        .output()
        .expect("cc runs");
    assert!(
        out.status.success(),
        "cc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    run_with_input(None, &exe, input)
}

/// One number per line as glibc's `scanf("%lf")` reads it back exactly (`nan`, `inf`).
pub fn scanf_input<'a>(values: impl IntoIterator<Item = &'a f64>) -> String {
    values
        .into_iter()
        .map(|x| {
            if x.is_nan() {
                "nan\n".to_string()
            } else if x.is_infinite() {
                format!("{}inf\n", if *x < 0.0 { "-" } else { "" })
            } else {
                format!("{x:?}\n")
            }
        })
        .collect()
}

/// Runs `exe` (by `runner`, an emulator, where one is given) with `input` on stdin.
pub fn run_with_input(runner: Option<&str>, exe: &std::path::Path, input: &str) -> String {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut cmd = match runner {
        Some(r) => {
            let mut c = Command::new(r);
            c.arg(exe);
            c
        }
        None => Command::new(exe),
    };
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{exe:?} failed");
    String::from_utf8(out.stdout).unwrap()
}

/// The shared part of the `ik_tracked` drivers: the header with its implementation, room
/// for 16 targets and their results, and `solve_all(n)`, which prints, for the `n` targets
/// read into `target`, the single calls' joints, status words and bounds (`CALL(t, j, s,
/// e)`), then the batch's (`CALL_MANY(n, t, j, s, e)`) into cleared buffers. A driver
/// defines `CALL` and `CALL_MANY` (with `-D`) and a `main` after this text.
pub const TRACKED_DRIVER_HEAD: &str = r#"
#include <stdio.h>
#define K_IMPLEMENTATION
#include "kernel.h"

#define MAXN 16
static double target[MAXN * K_TARGET_LEN], joints[MAXN * K_JOINTS_LEN];
static uint32_t status[MAXN * K_STATUS_LEN];
static double error[MAXN * K_ERROR_LEN];

static void print_all(int n) {
    int c, i;
    for (c = 0; c < n; c++) {
        for (i = 0; i < K_JOINTS_LEN; i++) printf("%.17g\n", joints[c * K_JOINTS_LEN + i]);
        for (i = 0; i < K_STATUS_LEN; i++) printf("%u\n", (unsigned)status[c * K_STATUS_LEN + i]);
        for (i = 0; i < K_ERROR_LEN; i++) printf("%.17g\n", error[c * K_ERROR_LEN + i]);
    }
}

static void solve_all(int n) {
    int c, i;
    for (c = 0; c < n; c++) {
        CALL(target + c * K_TARGET_LEN, joints + c * K_JOINTS_LEN, status + c * K_STATUS_LEN,
             error + c * K_ERROR_LEN);
    }
    print_all(n);
    for (i = 0; i < n * K_JOINTS_LEN; i++) joints[i] = 0.0;
    for (i = 0; i < n * K_STATUS_LEN; i++) status[i] = 0u;
    for (i = 0; i < n * K_ERROR_LEN; i++) error[i] = 0.0;
    CALL_MANY((size_t)n, target, joints, status, error);
    print_all(n);
}
"#;
