//! The emitted OPW kernels (C header compiled with `cc`, and the emitted Rust compiled with
//! `rustc`) equal the runtime's `OpwArm::inverse` and `forward_tensor` on random reachable
//! targets (forward kinematics of random joints), orders 0, 1 and 3, constant parameters
//! (the KUKA KR6 R700 sixx of `examples/kuka_kr6_r700_sixx.toml`, in metres) and runtime
//! parameters (a second arm with a lateral offset and calibrated offsets): joint
//! coefficients within a few ulps, status words identical; the batch entry points equal
//! the single calls. The header also builds as C++17 with -Werror, and for aarch64, where
//! it runs under user-mode emulation (NEON lanes) with the same results.

mod common;

use hmd_codegen::{
    c_header, c_header_with, opw_params_flat, rust_source, Axes, EmitOptions, KernelSpec,
    ScalarType,
};
use hmd_runtime::{DualTensor, Hmd, HyperState, OpwArm, OpwParameters, Status};
use hmd_test_kit::Rng;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The KUKA KR6 R700 sixx of `examples/kuka_kr6_r700_sixx.toml`, in metres (the
/// published values, as in hmd-runtime's tests).
fn kuka() -> OpwArm<f64> {
    OpwArm::new(
        OpwParameters {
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
    .unwrap()
}

/// A calibrated-looking arm: lateral offset b, small offsets, mixed signs.
fn calibrated() -> OpwArm<f64> {
    OpwArm::new(
        OpwParameters {
            a1: 0.15,
            a2: -0.11,
            b: 0.021,
            c1: 0.615,
            c2: 0.705,
            c3: 0.755,
            c4: 0.085,
        },
        [0.002, -1.5688, 0.001, -0.003, 0.0015, 3.1],
        [1, 1, -1, 1, -1, 1],
    )
    .unwrap()
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmd-codegen-opw-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(cmd: &mut Command) -> String {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn parse(s: &str) -> f64 {
    match s.trim() {
        "nan" | "-nan" | "NaN" => f64::NAN,
        t => t.parse().unwrap_or_else(|_| panic!("bad number {t:?}")),
    }
}

/// One test case with its runtime reference.
struct Case {
    fk_joints: Vec<f64>,
    target: Vec<f64>,
    want_fk: Vec<f64>,
    want_joints: Vec<f64>,
    want_status: Vec<u32>,
    /// `OpwBranch::error_estimate` of each slot.
    want_error: Vec<f64>,
}

fn random_joints<const K: usize>(rng: &mut Rng) -> [Hmd<f64, K>; 6] {
    core::array::from_fn(|_| {
        let re = core::array::from_fn(|k| {
            if k == 0 {
                rng.uniform(-2.8, 2.8)
            } else {
                rng.uniform(-1.0, 1.0)
            }
        });
        Hmd::from_coefficients(re, [0.0; K])
    })
}

fn flat_tensor<const K: usize>(t: &hmd_runtime::DualTensor<f64, K>) -> Vec<f64> {
    let mut out = Vec::new();
    for h in t.0.iter().flatten() {
        out.extend_from_slice(&h.re.c);
        out.extend_from_slice(&h.du.c);
    }
    out
}

/// A case from random joints; `wrist`: joint 5 at this angle (1e-3 rad: the estimate of
/// every order is above `OPW_ACCURACY`, not valid, but finite).
fn case<const K: usize>(arm: &OpwArm<f64>, rng: &mut Rng, wrist: Option<f64>) -> Case {
    let fk = random_joints::<K>(rng);
    let fk_joints: Vec<f64> = fk.iter().flat_map(|j| j.re.c).collect();
    let want_fk = flat_tensor(&arm.forward_tensor(&fk));
    let mut q = random_joints::<K>(rng);
    if let Some(q5) = wrist {
        q[4].re.c[0] = q5;
    }
    let target: HyperState<K> = arm.forward(&q);
    let sol = arm.inverse(&target);
    Case {
        fk_joints,
        target: flat_tensor(target.tensor()),
        want_fk,
        want_joints: sol
            .branches
            .iter()
            .flat_map(|b| b.joints.iter().flat_map(|j| j.re.c))
            .collect(),
        want_status: sol.branches.iter().map(|b| b.status.0).collect(),
        want_error: sol.branches.iter().map(|b| b.error_estimate).collect(),
    }
}

fn cases(arm: &OpwArm<f64>, order: usize, n: usize, seed: u64) -> Vec<Case> {
    cases_near_wrist(arm, order, n, seed, 4, 1e-3)
}

/// `n` cases, every `every`-th with joint 5 at `q5` rad.
fn cases_near_wrist(
    arm: &OpwArm<f64>,
    order: usize,
    n: usize,
    seed: u64,
    every: usize,
    q5: f64,
) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    (0..n)
        .enumerate()
        .map(|(i, _)| {
            let near_wrist = (i % every == every - 1).then_some(q5);
            match order {
                0 => case::<1>(arm, &mut rng, near_wrist),
                1 => case::<2>(arm, &mut rng, near_wrist),
                3 => case::<4>(arm, &mut rng, near_wrist),
                _ => unreachable!("orders 0, 1, 3"),
            }
        })
        .collect()
}

fn spec(order: usize, axes: Axes) -> KernelSpec {
    KernelSpec {
        name: "kuka_kr6_r700_sixx".into(),
        order,
        axes,
        scalar: ScalarType::F64,
    }
}

/// Input text: the number of cases, the 19 parameters, then per case fk joints and target.
fn input(arm: &OpwArm<f64>, cases: &[Case]) -> String {
    let mut s = format!("{}\n", cases.len());
    for x in opw_params_flat(arm) {
        s.push_str(&format!("{x:?}\n"));
    }
    for c in cases {
        for x in c.fk_joints.iter().chain(&c.target) {
            s.push_str(&format!("{x:?}\n"));
        }
    }
    s
}

/// `|a - b| <= ULPS eps max(1, |a|, |b|)` (NaN equals NaN); returns the largest ratio.
const ULPS: f64 = 4.0;

fn assert_ulps(what: &str, got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let mut worst: f64 = 0.0;
    for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
        if g == w || (g.is_nan() && w.is_nan()) {
            continue;
        }
        let r = (g - w).abs() / (f64::EPSILON * 1f64.max(g.abs()).max(w.abs()));
        assert!(
            r <= ULPS,
            "{what}: element {i}: got {g:e}, want {w:e} ({r:.1} eps)"
        );
        worst = worst.max(r);
    }
    worst
}

/// Checks the output text (per case: fk target, ik joints, status; then the batch
/// outputs of every case) against the references.
fn check_output(what: &str, text: &str, k: usize, cases: &[Case]) {
    let mut vals = text.split_whitespace().map(parse);
    let mut worst: f64 = 0.0;
    let mut singles = Vec::new();
    for (n, c) in cases.iter().enumerate() {
        let w = format!("{what} case {n}");
        let fk: Vec<f64> = vals.by_ref().take(18 * k).collect();
        worst = worst.max(assert_ulps(&format!("{w} fk"), &fk, &c.want_fk));
        let joints: Vec<f64> = vals.by_ref().take(48 * k).collect();
        worst = worst.max(assert_ulps(&format!("{w} ik"), &joints, &c.want_joints));
        let status: Vec<u32> = vals.by_ref().take(8).map(|x| x as u32).collect();
        assert_eq!(status, c.want_status, "{w}: status");
        let error: Vec<f64> = vals.by_ref().take(8).collect();
        check_error(
            &format!("{w} ik_error"),
            &error,
            &c.want_error,
            &status,
            1e-12,
        );
        singles.push((fk, joints, status, error));
    }
    // Batch: the single calls' numbers to rounding. The C batch runs on vector lanes with
    // its own sin, cos and atan2 (2 ulps from the C library's), so its items agree with the
    // single call within the bound of codegen/tests/c_batch.rs: 1e-13 relative for the
    // forward kinematics, 1e-10 on valid branches; status words identical.
    for (n, (fk, joints, status, error)) in singles.iter().enumerate() {
        let bfk: Vec<f64> = vals.by_ref().take(18 * k).collect();
        let bj: Vec<f64> = vals.by_ref().take(48 * k).collect();
        let bs: Vec<u32> = vals.by_ref().take(8).map(|x| x as u32).collect();
        assert_eq!(&bs, status, "{what} batch case {n}: status");
        let be: Vec<f64> = vals.by_ref().take(8).collect();
        check_error(
            &format!("{what} batch case {n} ik_error"),
            &be,
            error,
            status,
            1e-10,
        );
        for (i, (b, x)) in bfk.iter().zip(fk).enumerate() {
            assert!(
                (b - x).abs() <= 1e-13 * x.abs().max(1.0),
                "{what} batch case {n} fk {i}: {b:e} vs {x:e}"
            );
        }
        for (i, (b, x)) in bj.iter().zip(joints).enumerate() {
            let valid = status[i / (6 * k)] == hmd_runtime::Status::VALID.0;
            assert!(
                !valid || (b - x).abs() <= 1e-10 * x.abs().max(1.0),
                "{what} batch case {n} ik {i}: {b:e} vs {x:e}"
            );
        }
    }
    assert!(vals.next().is_none(), "{what}: extra output");
    // Valid branches exist (the targets are reachable by construction; a random one may
    // still be too near a singularity for the order).
    let with_valid = cases
        .iter()
        .filter(|c| c.want_status.contains(&hmd_runtime::Status::VALID.0))
        .count();
    assert!(
        2 * with_valid >= cases.len(),
        "{what}: {with_valid} of {} cases have a valid branch",
        cases.len()
    );
    eprintln!("{what}: worst difference {worst:.2} eps");
}

/// The compiled error estimates against `want` (the runtime's, or the single call's):
/// equal where infinite, within `rel` relative elsewhere, on every FINITE slot; valid
/// slots at most `OPW_ACCURACY`, the others above it (or NaN).
fn check_error(what: &str, got: &[f64], want: &[f64], status: &[u32], rel: f64) {
    assert_eq!(got.len(), 8, "{what}: length");
    for (i, ((&g, &w), &st)) in got.iter().zip(want).zip(status).enumerate() {
        if st & hmd_runtime::Status::FINITE.0 == 0 {
            // The runtime's estimate is infinite there; the kernel's is not compared
            // (it does not compute the joints), but it does not call the slot valid.
            assert!(
                g.is_nan() || g > hmd_runtime::OPW_ACCURACY,
                "{what}: slot {i}: {g:e}, not FINITE"
            );
            continue;
        }
        assert!(
            g == w || (g - w).abs() <= rel * w.abs(),
            "{what}: slot {i}: got {g:e}, want {w:e}"
        );
        let valid = st == hmd_runtime::Status::VALID.0;
        assert_eq!(
            g <= hmd_runtime::OPW_ACCURACY,
            valid,
            "{what}: slot {i}: estimate {g:e} with status {st}"
        );
    }
}

const C_DRIVER: &str = r#"
#include <stdio.h>
#define K_IMPLEMENTATION
#include "kernel.h"

#define MAXN 16
static double params[19];
static double fk_joints[MAXN * K_FK_JOINTS_LEN], fk_target[MAXN * K_TARGET_LEN];
static double target[MAXN * K_TARGET_LEN], joints[MAXN * K_JOINTS_LEN];
static uint32_t status[MAXN * K_STATUS_LEN];
static double error[MAXN * K_ERROR_LEN];

static double read1(void) {
    double x = 0.0;
    if (scanf("%lf", &x) != 1) { fprintf(stderr, "bad input\n"); }
    return x;
}

static void print_all(int n) {
    int c, i;
    for (c = 0; c < n; c++) {
        for (i = 0; i < K_TARGET_LEN; i++) printf("%.17g\n", fk_target[c * K_TARGET_LEN + i]);
        for (i = 0; i < K_JOINTS_LEN; i++) printf("%.17g\n", joints[c * K_JOINTS_LEN + i]);
        for (i = 0; i < K_STATUS_LEN; i++) printf("%u\n", (unsigned)status[c * K_STATUS_LEN + i]);
        for (i = 0; i < K_ERROR_LEN; i++) printf("%.17g\n", error[c * K_ERROR_LEN + i]);
    }
}

int main(void) {
    int n = 0, i, c;
    if (scanf("%d", &n) != 1 || n > MAXN) return 1;
    for (i = 0; i < 19; i++) params[i] = read1();
    for (c = 0; c < n; c++) {
        for (i = 0; i < K_FK_JOINTS_LEN; i++) fk_joints[c * K_FK_JOINTS_LEN + i] = read1();
        for (i = 0; i < K_TARGET_LEN; i++) target[c * K_TARGET_LEN + i] = read1();
    }
    (void)params;
    for (c = 0; c < n; c++) {
        CALL_FK(fk_joints + c * K_FK_JOINTS_LEN, fk_target + c * K_TARGET_LEN);
        CALL_IK(target + c * K_TARGET_LEN, joints + c * K_JOINTS_LEN, status + c * K_STATUS_LEN);
        CALL_IK_ERROR(target + c * K_TARGET_LEN, error + c * K_ERROR_LEN);
        /* The offset macros agree with the flat layout. */
        if (K_IK_JOINT_AT(7, 5, K_K - 1) != K_JOINTS_LEN - 1 || K_FK_JOINT_AT(5, K_K - 1) != K_FK_JOINTS_LEN - 1) return 2;
    }
    print_all(n);
    for (i = 0; i < n * K_TARGET_LEN; i++) fk_target[i] = 0.0;
    for (i = 0; i < n * K_JOINTS_LEN; i++) joints[i] = 0.0;
    for (i = 0; i < n * K_STATUS_LEN; i++) status[i] = 0u;
    for (i = 0; i < n * K_ERROR_LEN; i++) error[i] = 0.0;
    CALL_FK_MANY((size_t)n, fk_joints, fk_target);
    CALL_IK_MANY((size_t)n, target, joints, status);
    CALL_IK_ERROR_MANY((size_t)n, target, error);
    print_all(n);
    return 0;
}
"#;

/// Builds the C driver and checks its output; `cross`: built by this aarch64 cross compiler
/// (statically linked) and run under this emulator instead ([`common::aarch64_tools`]),
/// without the C++ build.
fn check_c(
    dir: &Path,
    arm: &OpwArm<f64>,
    runtime: bool,
    order: usize,
    cases: &[Case],
    cross: Option<(&str, &str)>,
) {
    let k = order + 1;
    let axes = if runtime {
        Axes::OpwRuntime
    } else {
        Axes::Opw(*arm)
    };
    let header = c_header(&spec(order, axes), "k").unwrap();
    assert!(
        header.contains("#define K_JOINTS_LEN ")
            && header.contains("K_IK_JOINT_AT(branch, joint, k)")
    );
    let sub = dir.join(format!(
        "o{order}{}{}",
        if runtime { "r" } else { "c" },
        if cross.is_some() { "-aarch64" } else { "" }
    ));
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::write(sub.join("kernel.h"), &header).unwrap();
    std::fs::write(sub.join("main.c"), C_DRIVER).unwrap();
    let p = if runtime { "params, " } else { "" };
    let defs = [
        format!("-DCALL_FK(j,t)=k_fk({p}j,t)"),
        format!("-DCALL_IK(t,j,s)=k_ik({p}t,j,s)"),
        format!("-DCALL_FK_MANY(n,j,t)=k_fk_many(n,{p}j,t)"),
        format!("-DCALL_IK_MANY(n,t,j,s)=k_ik_many(n,{p}t,j,s)"),
        format!("-DCALL_IK_ERROR(t,e)=k_ik_error({p}t,e)"),
        format!("-DCALL_IK_ERROR_MANY(n,t,e)=k_ik_error_many(n,{p}t,e)"),
    ];
    let exe = sub.join("driver");
    let (cc, runner) = match cross {
        Some((cc, qemu)) => (cc, Some(qemu)),
        None => ("cc", None),
    };
    run(Command::new(cc)
        .args(cross.map(|_| "-static"))
        .args(common::STRICT_C99)
        .args(&defs)
        .arg("-I")
        .arg(&sub)
        .arg(sub.join("main.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm"));
    let what = format!(
        "C{} order {order} runtime params {runtime}",
        if cross.is_some() {
            " on aarch64 (NEON lanes, emulated)"
        } else {
            ""
        }
    );
    if cross.is_some() {
        let text = common::run_with_input(runner, &exe, &input(arm, cases));
        check_output(&what, &text, k, cases);
        assert_neon_lanes(&what, &exe);
        return;
    }
    // As C++17, the kernels taken through extern "C" function pointers; without the lanes and
    // the dispatch copies (a third of this test's compile time): tests/c_header_modes.rs
    // compiles those as C++17 in every mode, OPW arms included.
    let pp = if runtime { "const double *, " } else { "" };
    let cpp = format!(
        "#define K_STATIC_INLINE\n#include \"kernel.h\"\n\
         extern \"C\" {{ typedef void ik_t({pp}const double *, double *, uint32_t *);\n\
         typedef void fk_t({pp}const double *, double *);\n\
         typedef void ik_many_t(size_t, {pp}const double *, double *, uint32_t *); }}\n\
         ik_t *use_ik() {{ return k_ik; }}\nfk_t *use_fk() {{ return k_fk; }}\n\
         ik_many_t *use_ik_many() {{ return k_ik_many; }}\n"
    );
    std::fs::write(sub.join("use.cpp"), cpp).unwrap();
    run(Command::new("c++")
        .args([
            "-std=c++17",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-DK_NO_LANES",
            "-DK_NO_DISPATCH",
            "-c",
            "-I",
        ])
        .arg(&sub)
        .arg(sub.join("use.cpp"))
        .arg("-o")
        .arg(sub.join("use.o")));
    let text = common::run_with_input(None, &exe, &input(arm, cases));
    check_output(&what, &text, k, cases);
}

/// The aarch64 program `exe` holds NEON lanes: more than 100 two-lane multiplies.
fn assert_neon_lanes(what: &str, exe: &Path) {
    let dis = run(Command::new("aarch64-linux-gnu-objdump").arg("-d").arg(exe));
    let fmul = dis
        .lines()
        .filter(|l| l.contains("fmul\tv") && l.contains(".2d"))
        .count();
    assert!(fmul > 100, "{what}: {fmul} NEON multiplies");
}

#[test]
fn c_opw_kernels_equal_the_runtime() {
    let dir = tmp_dir("c");
    for order in [0, 1, 3] {
        check_c_both_arms(&dir, order, [11, 23].map(|s| s + order as u64), None);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// [`check_c`] for the KUKA arm with constant parameters and the calibrated arm with
/// runtime parameters, 8 cases each from the seeds given.
fn check_c_both_arms(dir: &Path, order: usize, seeds: [u64; 2], cross: Option<(&str, &str)>) {
    for ((arm, runtime), seed) in [(kuka(), false), (calibrated(), true)].iter().zip(seeds) {
        check_c(
            dir,
            arm,
            *runtime,
            order,
            &cases(arm, order, 8, seed),
            cross,
        );
    }
}

/// The OPW header on aarch64, run: cross-compiled and run under user-mode emulation
/// (`.ci/run` installs gcc-aarch64-linux-gnu and qemu-user when it can), order 1, both
/// parameter kinds: the single calls within the same few ulps of the runtime as on
/// x86-64, the NEON batch items with the single calls' status words and coefficients to
/// the batch bound above. Without the tools the test says so and checks nothing.
#[test]
fn c_opw_kernels_on_aarch64_equal_the_runtime() {
    let Some(tools) = common::aarch64_tools() else {
        return;
    };
    let dir = tmp_dir("c-aarch64");
    check_c_both_arms(&dir, 1, [31, 37], Some(tools));
    std::fs::remove_dir_all(&dir).ok();
}

/// After [`common::TRACKED_DRIVER_HEAD`] (and `params`, before it: `CALL` may name
/// them): the parameters (the 19 of `OpwArm::params`, read whether the kernel takes them
/// or not), then each case's FK joints (skipped) and target.
const TRACKED_DRIVER_MAIN: &str = r#"
int main(void) {
    int n = 0, i, c;
    double skip;
    if (scanf("%d", &n) != 1 || n > MAXN) return 1;
    for (i = 0; i < 19; i++) if (scanf("%lf", &params[i]) != 1) return 1;
    for (c = 0; c < n; c++) {
        for (i = 0; i < K_FK_JOINTS_LEN; i++) if (scanf("%lf", &skip) != 1) return 1;
        for (i = 0; i < K_TARGET_LEN; i++) if (scanf("%lf", &target[c * K_TARGET_LEN + i]) != 1) return 1;
    }
    (void)params;
    solve_all(n);
    return 0;
}
"#;

/// The runtime's `inverse_tracked_raw` of a case: joint coefficients, status words, bounds.
fn tracked_reference(arm: &OpwArm<f64>, k: usize, c: &Case) -> (Vec<f64>, Vec<u32>, Vec<f64>) {
    fn of<const K: usize>(arm: &OpwArm<f64>, t: &[f64]) -> (Vec<f64>, Vec<u32>, Vec<f64>) {
        let (raw, bounds) = arm.inverse_tracked_raw(&DualTensor::<f64, K>::from_flat(t).unwrap());
        let joints = raw.joints.iter().flatten().flat_map(|j| j.re.c).collect();
        (joints, raw.status_bits().to_vec(), bounds.to_vec())
    }
    match k {
        1 => of::<1>(arm, &c.target),
        2 => of::<2>(arm, &c.target),
        4 => of::<4>(arm, &c.target),
        _ => unreachable!("orders 0, 1, 3"),
    }
}

/// `ik_tracked` (`--tracked`, `EmitOptions::tracked`) of an OPW arm, compiled with -Werror,
/// equals the runtime's `OpwArm::inverse_tracked_raw`: joint coefficients within a few
/// ulps, status words identical, the bound within `1e-9` relative (GCC contracts `a * b +
/// c` into an FMA in the dispatched copies); the batch (`ik_tracked_many`, on lanes where
/// `lanes` is set) gives the single calls' status words, their valid coefficients within
/// 1e-10 and bounds within 1e-6 relative. Near the wrist singularity (every other case,
/// q5 a quarter of the order's smallest accepted measure) the conditioning rule rejects
/// every slot and the running bound accepts the accurate ones: the test asserts such slots
/// exist.
///
/// With `cross` (an aarch64 compiler and `qemu-aarch64`), the header is compiled for
/// aarch64 with its NEON lanes and run under the emulator, to the same bounds.
fn check_c_tracked(
    dir: &Path,
    arm: &OpwArm<f64>,
    (runtime, order, lanes): (bool, usize, bool),
    cross: Option<(&str, &str)>,
) {
    let k = order + 1;
    let axes = if runtime {
        Axes::OpwRuntime
    } else {
        Axes::Opw(*arm)
    };
    let options = EmitOptions {
        tracked: true,
        ..EmitOptions::default()
    };
    let header = c_header_with(&spec(order, axes), "k", &options).unwrap();
    assert!(header.contains("void k_ik_tracked_many("), "no batch entry");
    let sub = dir.join(format!(
        "t{order}{}{}",
        if runtime { "r" } else { "c" },
        if cross.is_some() { "-aarch64" } else { "" }
    ));
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::write(sub.join("kernel.h"), &header).unwrap();
    std::fs::write(
        sub.join("main.c"),
        [
            "static double params[19];\n",
            common::TRACKED_DRIVER_HEAD,
            TRACKED_DRIVER_MAIN,
        ]
        .concat(),
    )
    .unwrap();
    let p = if runtime { "params, " } else { "" };
    let exe = sub.join("driver");
    let mut cc = Command::new(cross.map_or("cc", |(cc, _)| cc));
    cc.args(cross.map(|_| "-static"))
        .args(common::STRICT_C99)
        .arg(format!("-DCALL(t,j,s,e)=k_ik_tracked({p}t,j,s,e)"))
        .arg(format!(
            "-DCALL_MANY(n,t,j,s,e)=k_ik_tracked_many(n,{p}t,j,s,e)"
        ));
    if !lanes {
        // The lanes and dispatch copies are most of the compile time.
        cc.args(["-O1", "-DK_NO_LANES", "-DK_NO_DISPATCH"]);
    }
    run(cc
        .arg("-I")
        .arg(&sub)
        .arg(sub.join("main.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm"));
    let q5 = hmd_runtime::opw_min_conditioning(order) / 2.0;
    let cases = cases_near_wrist(arm, order, 16, 71 + order as u64, 2, q5);
    let text = common::run_with_input(cross.map(|(_, qemu)| qemu), &exe, &input(arm, &cases));
    let mut vals = text.split_whitespace().map(parse);
    let what = format!(
        "C ik_tracked order {order} runtime params {runtime} lanes {lanes}{}",
        if cross.is_some() {
            " on aarch64 (NEON lanes, emulated)"
        } else {
            ""
        }
    );
    let (mut accepted, mut rescued) = (0, 0);
    let mut singles = Vec::new();
    for (n, c) in cases.iter().enumerate() {
        let w = format!("{what} case {n}");
        let (want_j, want_s, want_b) = tracked_reference(arm, k, c);
        let joints: Vec<f64> = vals.by_ref().take(48 * k).collect();
        assert_ulps(&format!("{w} joints"), &joints, &want_j);
        let status: Vec<u32> = vals.by_ref().take(8).map(|x| x as u32).collect();
        assert_eq!(status, want_s, "{w}: status");
        let bounds: Vec<f64> = vals.by_ref().take(8).collect();
        for (i, (&g, &b)) in bounds.iter().zip(&want_b).enumerate() {
            assert!(
                g == b || (g - b).abs() <= 1e-9 * b.abs(),
                "{w}: slot {i}: bound {g:e}, runtime {b:e}"
            );
            let valid = status[i] == Status::VALID.0;
            assert_eq!(valid, g <= hmd_runtime::OPW_ACCURACY, "{w}: slot {i}");
            accepted += usize::from(valid);
            rescued += usize::from(valid && c.want_status[i] != Status::VALID.0);
        }
        singles.push((joints, status, bounds));
    }
    for (n, (joints, status, bounds)) in singles.iter().enumerate() {
        let w = format!("{what} batch case {n}");
        let bj: Vec<f64> = vals.by_ref().take(48 * k).collect();
        let bs: Vec<u32> = vals.by_ref().take(8).map(|x| x as u32).collect();
        hmd_test_kit::assert_batch_item((joints, status), (&bj, &bs), Status::VALID.0, 1e-10, &w);
        let bb: Vec<f64> = vals.by_ref().take(8).collect();
        for (i, (g, b)) in bb.iter().zip(bounds).enumerate() {
            assert!(
                g == b || (g - b).abs() <= 1e-6 * b.abs(),
                "{w}: slot {i}: bound {g:e}, single call {b:e}"
            );
        }
    }
    assert!(vals.next().is_none(), "{what}: extra output");
    if cross.is_some() {
        assert_neon_lanes(&what, &exe);
    }
    assert!(accepted >= 16, "{what}: only {accepted} valid slots");
    // At order 0 the rule is nearly as sharp as the bound near the wrist (both ~ eps /
    // q5); at higher orders the rule, a worst case, is the looser.
    assert!(
        order == 0 || rescued > 0,
        "{what}: no slot valid by the bound that the rule rejects"
    );
    eprintln!("{what}: {accepted} valid slots, {rescued} of them rejected by ik's rule");
}

#[test]
fn c_opw_ik_tracked_equals_the_runtime() {
    let dir = tmp_dir("c-tracked");
    check_c_tracked(&dir, &kuka(), (false, 0, false), None);
    check_c_tracked(&dir, &kuka(), (false, 3, false), None);
    // Runtime parameters with the lanes and the dispatched copies (their compile time is
    // why order 1).
    check_c_tracked(&dir, &calibrated(), (true, 1, true), None);
    std::fs::remove_dir_all(&dir).ok();
}

/// `ik_tracked` on aarch64 (cross-compiled, run under `qemu-aarch64`), order 1, constant
/// parameters, with the NEON lanes: the same checks as on x86-64. Without the tools the
/// test says so and checks nothing.
#[test]
fn c_opw_ik_tracked_on_aarch64_equals_the_runtime() {
    let Some(tools) = common::aarch64_tools() else {
        return;
    };
    let dir = tmp_dir("c-tracked-aarch64");
    check_c_tracked(&dir, &kuka(), (false, 1, true), Some(tools));
    std::fs::remove_dir_all(&dir).ok();
}

/// The folder of this test's dependencies and the newest `hmd_runtime` rlib in it.
fn runtime_rlib() -> (PathBuf, PathBuf) {
    let deps = std::env::current_exe()
        .unwrap()
        .parent()
        .unwrap()
        .to_path_buf();
    let rlib = std::fs::read_dir(&deps)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.starts_with("libhmd_runtime-") && n.ends_with(".rlib")
        })
        .max_by_key(|e| e.metadata().and_then(|m| m.modified()).ok())
        .expect("hmd-runtime's rlib beside the test binary")
        .path();
    (deps, rlib)
}

/// A `main` for the emitted Rust: reads the input of [`input`], prints as the C driver.
fn rust_main(k: usize, runtime: bool) -> String {
    let (t, j, fj) = (18 * k, 48 * k, 6 * k);
    let p = if runtime { "&params, " } else { "" };
    let pb = if runtime { "&params, " } else { "" };
    format!(
        r#"
fn main() {{
    use std::io::Read;
    let mut s = String::new();
    std::io::stdin().read_to_string(&mut s).unwrap();
    let mut v = s.split_whitespace();
    let n: usize = v.next().unwrap().parse().unwrap();
    let mut v = v.map(|x| x.parse::<f64>().unwrap());
    let mut params = [0.0f64; 19];
    for x in params.iter_mut() {{ *x = v.next().unwrap(); }}
    let _ = &params;
    let mut fkj = vec![[0.0f64; {fj}]; n];
    let mut tg = vec![[0.0f64; {t}]; n];
    for c in 0..n {{
        for x in fkj[c].iter_mut() {{ *x = v.next().unwrap(); }}
        for x in tg[c].iter_mut() {{ *x = v.next().unwrap(); }}
    }}
    let mut fkt = vec![[0.0f64; {t}]; n];
    let mut jo = vec![[0.0f64; {j}]; n];
    let mut st = vec![[0u32; 8]; n];
    let mut er = vec![[0.0f64; 8]; n];
    let print = |fkt: &[[f64; {t}]], jo: &[[f64; {j}]], st: &[[u32; 8]], er: &[[f64; 8]]| {{
        for c in 0..n {{
            for x in fkt[c].iter() {{ println!("{{x:?}}"); }}
            for x in jo[c].iter() {{ println!("{{x:?}}"); }}
            for x in st[c].iter() {{ println!("{{x}}"); }}
            for x in er[c].iter() {{ println!("{{x:?}}"); }}
        }}
    }};
    for c in 0..n {{
        fk_flat({p}&fkj[c], &mut fkt[c]);
        ik_flat({p}&tg[c], &mut jo[c], &mut st[c]);
        ik_error_flat({p}&tg[c], &mut er[c]);
    }}
    print(&fkt, &jo, &st, &er);
    let mut fkt = vec![[0.0f64; {t}]; n];
    let mut jo = vec![[0.0f64; {j}]; n];
    let mut st = vec![[0u32; 8]; n];
    let mut er = vec![[0.0f64; 8]; n];
    fk_many({pb}&fkj, &mut fkt).unwrap();
    ik_many_par(2, {pb}&tg, &mut jo, &mut st).unwrap();
    ik_error_many({pb}&tg, &mut er).unwrap();
    print(&fkt, &jo, &st, &er);
}}
"#
    )
}

#[test]
fn rust_opw_kernels_equal_the_runtime() {
    let dir = tmp_dir("rust");
    let (deps, runtime_lib) = runtime_rlib();
    for order in [0, 1, 3] {
        for runtime in [false, true] {
            let arm = if runtime { calibrated() } else { kuka() };
            let axes = if runtime {
                Axes::OpwRuntime
            } else {
                Axes::Opw(arm)
            };
            let src = rust_source(&spec(order, axes)).unwrap();
            assert!(src.contains("pub fn ik_flat") && src.contains("pub fn ik_many"));
            let tag = format!("o{order}{}", if runtime { "r" } else { "c" });
            let rs = dir.join(format!("{tag}.rs"));
            let exe = dir.join(&tag);
            std::fs::write(&rs, format!("{src}\n{}", rust_main(order + 1, runtime))).unwrap();
            run(Command::new("rustc")
                .args([
                    "--edition",
                    "2021",
                    "-C",
                    "opt-level=1",
                    "-A",
                    "warnings",
                    "-o",
                ])
                .arg(&exe)
                .arg("-L")
                .arg(format!("dependency={}", deps.display()))
                .arg("--extern")
                .arg(format!("hmd_runtime={}", runtime_lib.display()))
                .arg(&rs));
            let cases = cases(&arm, order, 6, 101 + order as u64);
            let text = common::run_with_input(None, &exe, &input(&arm, &cases));
            check_output(
                &format!("Rust order {order} runtime params {runtime}"),
                &text,
                order + 1,
                &cases,
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn opw_c_bindings_are_printed_from_the_abi() {
    let text = hmd_codegen::rust_c_bindings(&spec(2, Axes::OpwRuntime), "kr6").unwrap();
    let b: String = text.split_whitespace().collect();
    assert!(
        b.contains("pubfnkr6_ik(params:*constf64,target:*constf64,joints:*mutf64,status:*mutu32"),
        "{text}"
    );
    assert!(
        b.contains(
            "pubfnkr6_ik(params:&[f64;19],target:&[f64;54],joints:&mut[f64;144],status:&mut[u32;8]"
        ),
        "{text}"
    );
    assert!(
        b.contains("kr6_ik_many") && b.contains("kr6_fk_many"),
        "{b}"
    );
}

#[test]
fn opw_specs_are_checked() {
    use hmd_codegen::CodegenError;
    let bad = OpwArm::new_unchecked(
        OpwParameters {
            c2: -0.1,
            ..*kuka().parameters()
        },
        [0.0; 6],
        [1.0; 6],
    );
    let e = c_header(&spec(1, Axes::Opw(bad)), "k").unwrap_err();
    assert!(matches!(e, CodegenError::Opw { .. }), "{e}");
    assert!(e.to_string().contains("c2"), "{e}");
    let bad_sign = OpwArm::new_unchecked(
        *kuka().parameters(),
        [0.0; 6],
        [1.0, 1.0, 0.5, 1.0, 1.0, 1.0],
    );
    let e = c_header(&spec(1, Axes::Opw(bad_sign)), "k").unwrap_err();
    assert!(e.to_string().contains("sign correction of joint 3"), "{e}");
    let e = c_header(
        &KernelSpec {
            scalar: ScalarType::F32,
            ..spec(1, Axes::OpwRuntime)
        },
        "k",
    )
    .unwrap_err();
    assert!(matches!(e, CodegenError::OpwScalar(_)), "{e}");
    let e = hmd_codegen::kernel(
        hmd_codegen::abi::KernelKind::CheckAxes,
        &spec(1, Axes::Opw(kuka())),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("ik, fk, ik_error and ik_tracked only"),
        "{e}"
    );
    assert!(matches!(
        c_header(&spec(11, Axes::OpwRuntime), "k"),
        Err(CodegenError::Order(11))
    ));
}

/// `k_check_params` of a runtime-parameter header, compiled with `-Werror`, on good and
/// bad parameter vectors: the bits written out from `OpwArm::new`'s conditions in plain
/// f64 (test-kit), which `hmd_runtime::opw_params_flags` must also give; and the IK of
/// every vector that fails has no valid branch. The Rust module has `check_params_flat`.
#[test]
fn c_params_check_names_the_failing_condition() {
    use hmd_test_kit::opw_params::{cases, expected_bits};
    let dir = tmp_dir("check-params");
    let header = c_header(&spec(1, Axes::OpwRuntime), "k").unwrap();
    assert!(header.contains("#define K_PARAMS_VALID 15u"), "{header}");
    std::fs::write(dir.join("kernel.h"), &header).unwrap();
    let main = r#"
#include <stdio.h>
#define K_IMPLEMENTATION
#include "kernel.h"
int main(void) {
    double params[K_PARAMS_LEN], target[K_TARGET_LEN], joints[K_JOINTS_LEN];
    const double fk_joints[K_FK_JOINTS_LEN] = {0.3, 0.1, -1.2, 0.0, 0.7, 0.2, 0.2, 0.0, 0.9, 0.1, -1.1, 0.3};
    uint32_t flags[K_PARAMS_FLAGS_LEN], status[K_STATUS_LEN];
    int i, valid;
    const double kr6[K_PARAMS_LEN] = {0.025, -0.035, 0.0, 0.4, 0.315, 0.365, 0.08, 0.0,
        -1.5707963267948966, 0.0, 0.0, 0.0, 0.0, -1.0, 1.0, 1.0, -1.0, 1.0, -1.0};
    k_fk(kr6, fk_joints, target);
    for (;;) {
        for (i = 0; i < K_PARAMS_LEN; i++) if (scanf("%lf", &params[i]) != 1) return 0;
        k_check_params(params, flags);
        k_ik(params, target, joints, status);
        for (valid = 0, i = 0; i < K_STATUS_LEN; i++) valid += status[i] == K_VALID;
        printf("%u %d\n", (unsigned)flags[0], valid);
    }
}
"#;
    let cases = cases();
    let input = common::scanf_input(cases.iter().flat_map(|(_, v)| v));
    let out = common::run_c_driver(&dir, main, &input);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), cases.len(), "{out}");
    for ((what, v), line) in cases.iter().zip(lines) {
        let (flags, valid) = line.split_once(' ').unwrap();
        let flags: u32 = flags.parse().unwrap();
        let valid: usize = valid.parse().unwrap();
        let want = expected_bits(v);
        assert_eq!(flags, want, "{what}: C check_params");
        assert_eq!(
            hmd_runtime::opw_params_flags(v) as u32,
            want,
            "{what}: runtime"
        );
        if want != hmd_runtime::OPW_PARAMS_VALID {
            assert_eq!(valid, 0, "{what}: a valid branch from bad parameters");
        } else if what == "KR6" {
            assert!(valid > 0, "{what}: the target's own arm");
        }
    }
    let rust = rust_source(&spec(1, Axes::OpwRuntime)).unwrap();
    assert!(
        rust.contains("pub fn check_params_flat(params: &[f64; 19], flags: &mut [u32; 1])"),
        "{rust}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
