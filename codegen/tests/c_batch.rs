//! The C batch entry points (`P_ik_many`, `P_fk_many`, `P_ik_error_many`) and the
//! run-time dispatch (`P_IFUNC`: x86-64-v4, v3 and baseline copies behind an ifunc): compiled with -Wall -Wextra
//! -Wpedantic -Werror as C99 and C++17; every batch item bit-identical to the single
//! call in the same build for n = 0, 1, 7, 8, 9, 1000 (0 items: nothing written);
//! `P_NO_DISPATCH` gives plain symbols; the dispatched build (GNU C, FMA contraction on)
//! agrees with the plain ISO C99 build: status words identical, coefficients of valid
//! branches within 1e-10 relative (`max(1, |x|)`; observed about 1e-12, invalid branches
//! near the singular set about 1e-10), the ISO C99 dispatched build bit-identical. On
//! aarch64 (cross-compiled, run under user-mode emulation) the NEON batch agrees the same
//! way with its single call and with the x86-64 build.

mod common;
use common::*;
use hmd_codegen::{c_header, Axes};
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmd-batch-{}-{name}", std::process::id()));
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

/// The test program: joints -> fk_many -> targets (checked against fk), ik_many and
/// ik_error_many against ik and ik_error item by item (memcmp), then the batch results
/// of n = 1000 printed as hex floats. `AX` is the axes argument (empty or `axes, `).
const PROGRAM: &str = r#"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "k.h"
static int check(size_t n, const double *axes) {
    size_t i, j;
    double *fj = (double *)malloc((n + 1) * K_FK_JOINTS_LEN * sizeof(double));
    double *t = (double *)malloc((n + 1) * K_TARGET_LEN * sizeof(double));
    double *jo = (double *)malloc((n + 1) * K_JOINTS_LEN * sizeof(double));
    uint32_t *st = (uint32_t *)malloc((n + 1) * K_STATUS_LEN * sizeof(uint32_t));
    double *er = (double *)malloc((n + 1) * K_ERROR_LEN * sizeof(double));
    double one_t[K_TARGET_LEN], one_j[K_JOINTS_LEN], one_e[K_ERROR_LEN];
    uint32_t one_s[K_STATUS_LEN];
    unsigned seed = 12345u;
    int bad = 0;
    (void)axes;
    for (i = 0; i < (n + 1) * K_FK_JOINTS_LEN; i++) {
        seed = seed * 1103515245u + 12345u;
        fj[i] = ((double)(seed >> 8) / 16777216.0) * 3.0 - 1.5;
    }
    /* A sentinel after the n items: a batch of n writes nothing past it. */
    t[n * K_TARGET_LEN] = 42.0; jo[n * K_JOINTS_LEN] = 42.0; st[n * K_STATUS_LEN] = 42u; er[n * K_ERROR_LEN] = 42.0;
    k_fk_many(n, AX fj, t);
    /* Every 17th item from the fourth on gets a NaN or infinite entry: the status bound's
     * maxima see it, and the emitters drop the NaN test of a max whose other operand is
     * never NaN, so batch and single call must agree on these items too. */
    for (i = 3; i < n; i += 17) {
        const double bad[3] = {NAN, INFINITY, -INFINITY};
        t[i * K_TARGET_LEN + (i * 7) % K_TARGET_LEN] = bad[(i / 17) % 3];
    }
    k_ik_many(n, AX t, jo, st);
    k_ik_error_many(n, AX t, er);
    if (t[n * K_TARGET_LEN] != 42.0 || jo[n * K_JOINTS_LEN] != 42.0 || st[n * K_STATUS_LEN] != 42u || er[n * K_ERROR_LEN] != 42.0) {
        printf("n=%u: wrote past the batch\n", (unsigned)n); bad = 1;
    }
    for (i = 0; i < n; i++) {
        const int poisoned = i % 17 == 3;
        k_fk(AX fj + i * K_FK_JOINTS_LEN, one_t);
#if EXACT
        if (!poisoned && memcmp(one_t, t + i * K_TARGET_LEN, sizeof one_t)) { printf("fk item %u differs\n", (unsigned)i); bad = 1; }
#else
        /* The lanes' own sin and cos are within 2 ulps of the C library's. */
        for (j = 0; !poisoned && j < K_TARGET_LEN; j++) {
            double x = one_t[j], y = t[i * K_TARGET_LEN + j];
            double m = fabs(x) > 1.0 ? fabs(x) : 1.0;
            if (!(fabs(x - y) <= 1e-13 * m)) { printf("fk item %u differs: %a %a\n", (unsigned)i, x, y); bad = 1; }
        }
#endif
        k_ik(AX t + i * K_TARGET_LEN, one_j, one_s);
        if (memcmp(one_s, st + i * K_STATUS_LEN, sizeof one_s)) { printf("ik status %u differs\n", (unsigned)i); bad = 1; }
#if EXACT
        if (memcmp(one_j, jo + i * K_JOINTS_LEN, sizeof one_j)) { printf("ik item %u differs\n", (unsigned)i); bad = 1; }
#else
        for (j = 0; j < K_JOINTS_LEN; j++) {
            double x = one_j[j], y = jo[i * K_JOINTS_LEN + j];
            double m = fabs(x) > 1.0 ? fabs(x) : 1.0;
            if (one_s[j / (K_JOINTS_LEN / 2)] == K_VALID && !(fabs(x - y) <= 1e-10 * m)) { printf("ik item %u differs: %a %a\n", (unsigned)i, x, y); bad = 1; }
        }
#endif
        k_ik_error(AX t + i * K_TARGET_LEN, one_e);
        for (j = 0; j < K_ERROR_LEN; j++) {
            double x = one_e[j], y = er[i * K_ERROR_LEN + j];
            /* Equal (or within 1e-6 relative under contraction: an estimate), or both NaN (a
             * NaN's sign and payload are not specified). Under contraction, both above 1e-6
             * (1000 times the validity bound 1e-9) also agree: so near the singular set, the
             * estimate's conditioning terms (m1, g) have lost their digits to cancellation,
             * and rounding alone moves it by orders of magnitude (item 721 of the order-3
             * batch: 9.8e5 without contraction, 3.2e4 and 5.7e4 with it), while its verdict,
             * far from valid, is the same. */
            if (!(x == y || (x != x && y != y) || (!EXACT && (fabs(x - y) <= 1e-6 * fabs(x) || (x > 1e-6 && y > 1e-6))))) { printf("ik_error item %u differs: %a %a\n", (unsigned)i, x, y); bad = 1; }
        }
    }
    if (n == 1000) {
        for (i = 0; i < n; i++) {
            /* Compared across builds (FMA or not, x86-64 or aarch64): valid targets only. */
            if (i % 17 == 3) continue;
            printf("S %u %u\n", (unsigned)st[2 * i], (unsigned)st[2 * i + 1]);
            for (j = 0; j < K_JOINTS_LEN; j++) printf("J %a\n", jo[i * K_JOINTS_LEN + j]);
        }
    }
    free(fj); free(t); free(jo); free(st); free(er);
    return bad;
}
int main(void) {
    static const size_t ns[] = {0, 1, 7, 8, 9, 1000};
    size_t i;
    int bad = 0;
    const double axes[18] = {AXES};
    for (i = 0; i < sizeof ns / sizeof ns[0]; i++) bad |= check(ns[i], axes);
    printf("%s\n", bad ? "BAD" : "OK");
    return bad;
}
"#;

const WARN: &[&str] = &["-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror"];

/// Compiles and runs the program with the compiler `cc` and `flags`; its output lines.
fn build_run(dir: &Path, tag: &str, cc: &str, ext: &str, flags: &[&str], axes: &str) -> String {
    build_run_on(dir, tag, cc, None, ext, flags, axes)
}

/// [`build_run`], the program run by `runner` (an emulator) where one is given.
fn build_run_on(
    dir: &Path,
    tag: &str,
    cc: &str,
    runner: Option<&str>,
    ext: &str,
    flags: &[&str],
    axes: &str,
) -> String {
    let src = format!(
        "#define K_IMPLEMENTATION\n{}",
        PROGRAM
            .replace("AXES", axes)
            .replace("AX ", if axes.is_empty() { "" } else { "axes, " })
    );
    let src = src.replace("const double axes[18] = {};", "const double *axes = NULL;");
    let file = dir.join(format!("{tag}.{ext}"));
    std::fs::write(&file, src).unwrap();
    let exe = dir.join(tag);
    run(Command::new(cc)
        .args(WARN)
        .args(flags)
        .arg("-I")
        .arg(dir)
        .arg(&file)
        .arg("-o")
        .arg(&exe)
        .arg("-lm"));
    let out = match runner {
        Some(r) => run(Command::new(r).arg(&exe)),
        None => run(&mut Command::new(&exe)),
    };
    assert!(out.ends_with("OK\n"), "{tag}: {out}");
    out
}

/// Compares two outputs: status words identical; returns the number of coefficients
/// compared and the largest relative difference `|x - y| / max(1, |x|)` on valid branches
/// (status 15) and on all branches with finite values.
fn compare(a: &str, b: &str, what: &str, k: usize) -> (usize, f64, f64) {
    let (mut n, mut valid, mut all) = (0, 0.0f64, 0.0f64);
    let la: Vec<&str> = a.lines().collect();
    let lb: Vec<&str> = b.lines().collect();
    assert_eq!(la.len(), lb.len(), "{what}: line counts");
    let per_branch = 3 * 2 * k;
    let mut status = [0u32; 2];
    let mut j = 0;
    for (x, y) in la.iter().zip(&lb) {
        if let Some(s) = x.strip_prefix("S ") {
            assert_eq!(x, y, "{what}: status words");
            let w: Vec<u32> = s.split(' ').map(|w| w.parse().unwrap()).collect();
            status = [w[0], w[1]];
            j = 0;
        } else if let (Some(x), Some(y)) = (x.strip_prefix("J "), y.strip_prefix("J ")) {
            let (x, y) = (hex(x), hex(y));
            let branch = j / per_branch;
            j += 1;
            n += 1;
            if x.is_finite() && y.is_finite() {
                let e = (x - y).abs() / x.abs().max(1.0);
                all = all.max(e);
                if status[branch] == 15 {
                    valid = valid.max(e);
                }
            } else {
                assert_eq!(x.is_finite(), y.is_finite(), "{what}: finiteness");
            }
        }
    }
    (n, valid, all)
}

/// Parses C's `%a` output (`0x1.8p+1`, `-0x0p+0`, `inf`, `nan`).
fn hex(s: &str) -> f64 {
    let (neg, s) = s.strip_prefix('-').map_or((false, s), |r| (true, r));
    let v = match s {
        "inf" => f64::INFINITY,
        "nan" => f64::NAN,
        _ => {
            let s = s.strip_prefix("0x").expect("a hex float");
            let (m, e) = s.split_once('p').expect("an exponent");
            let (int, frac) = m.split_once('.').unwrap_or((m, ""));
            let mut v = u64::from_str_radix(int, 16).unwrap() as f64;
            let mut scale = 1.0 / 16.0;
            for c in frac.chars() {
                v += c.to_digit(16).unwrap() as f64 * scale;
                scale /= 16.0;
            }
            v * 2f64.powi(e.parse::<i32>().unwrap())
        }
    };
    if neg {
        -v
    } else {
        v
    }
}

/// The paper arm's header at `order` (constant or runtime axes), written as `k.h` into a
/// fresh folder named after `name`: the folder, the tag (`"c"` or `"r"`) and the axes as
/// the program's C initializer (empty for constant axes).
fn paper_header(name: &str, order: usize, runtime: bool) -> (PathBuf, &'static str, String) {
    let tag = if runtime { "r" } else { "c" };
    let dir = tmp_dir(&format!("{name}-{order}{tag}"));
    let lines = paper_lines();
    let (axes, values) = if runtime {
        let ax: Vec<String> = axes_flat(&lines).iter().map(|x| format!("{x:?}")).collect();
        (Axes::Runtime, ax.join(", "))
    } else {
        (Axes::Constant(lines), String::new())
    };
    std::fs::write(dir.join("k.h"), c_header(&spec(order, axes), "k").unwrap()).unwrap();
    (dir, tag, values)
}

// Each build compiles three copies per entry point: order 3 with constant axes only. One
// test per case, so that the test harness runs them on parallel threads.
#[test]
fn batch_equals_single_call_and_dispatch_agrees_with_plain_code_order_0() {
    batch_equals_single_call_and_dispatch_agrees_with_plain_code(0, false);
}

#[test]
fn batch_equals_single_call_and_dispatch_agrees_with_plain_code_order_0_runtime_axes() {
    batch_equals_single_call_and_dispatch_agrees_with_plain_code(0, true);
}

#[test]
fn batch_equals_single_call_and_dispatch_agrees_with_plain_code_order_3() {
    batch_equals_single_call_and_dispatch_agrees_with_plain_code(3, false);
}

fn batch_equals_single_call_and_dispatch_agrees_with_plain_code(order: usize, runtime: bool) {
    let (dir, tag, values) = paper_header("run", order, runtime);
    let values = values.as_str();
    let what = format!("order {order} {tag}");
    // Without lanes (P_NO_LANES: a loop over the single call) and without contraction
    // (ISO C, or -ffp-contract=off) batch and single call are bit-identical
    // (EXACT=1). The lanes use their own vector sin, cos and atan2 (a few ulps from
    // the C library's), and GCC's GNU C and C++ modes contract a*b+c into FMA in the
    // x86-64-v3/v4 code, differently in the lanes and in the single call.
    let exact = ["-std=c99", "-DK_NO_DISPATCH", "-DK_NO_LANES", "-DEXACT=1"];
    let plain = build_run(&dir, "plain", "gcc", "c", &exact, values);
    let iso = build_run(
        &dir,
        "iso",
        "gcc",
        "c",
        &["-std=c99", "-DK_NO_LANES", "-DEXACT=1"],
        values,
    );
    let off = [
        "-std=gnu99",
        "-ffp-contract=off",
        "-DK_NO_LANES",
        "-DEXACT=1",
    ];
    let gnu_off = build_run(&dir, "gnuoff", "gcc", "c", &off, values);
    assert_eq!(plain, gnu_off, "{what}: GNU C without contraction vs plain");
    // ISO C: no contraction, every copy computes the same operations.
    assert_eq!(plain, iso, "{what}: ISO C99 dispatched vs plain");
    // Each lane width, forced, against the plain loop. A width this CPU lacks is
    // capped to its widest below (P_LANES_WIDTH is a cap): the program must still
    // run, never stop on an illegal instruction, and agree (checked at order 0,
    // where a build is quick; the cap is the same code at every order).
    for (width, ok) in hmd_test_kit::c_lane_widths() {
        if !ok && order != 0 {
            println!("{what}: {width} lanes not run (the CPU lacks the instruction set)");
            continue;
        }
        if !ok {
            println!(
                "{what}: {width} lanes capped to the CPU's widest (it lacks the instruction set)"
            );
        }
        let w = format!("-DK_LANES_WIDTH={width}");
        let lanes = build_run(
            &dir,
            &format!("lanes{width}"),
            "gcc",
            "c",
            &["-std=c99", &w, "-DEXACT=0"],
            values,
        );
        let (n, valid, all) = compare(&plain, &lanes, &what, order + 1);
        println!(
                    "{what}: {width} lanes vs plain, {n} coefficients: max rel. diff valid branches {valid:e}, all finite {all:e}"
                );
        assert!(valid <= 1e-10, "{what}, {width} lanes: {valid:e}");
    }
    // Without the x86 dispatch (P_NO_DISPATCH, and every other architecture): the
    // 2-lane body only, with no instruction-set attribute.
    let lanes2 = build_run(
        &dir,
        "lanes2plain",
        "gcc",
        "c",
        &["-std=c99", "-DK_NO_DISPATCH", "-DEXACT=0"],
        values,
    );
    let (_, valid2, _) = compare(&plain, &lanes2, &what, order + 1);
    assert!(
        valid2 <= 1e-10,
        "{what}, 2 lanes without dispatch: {valid2:e}"
    );
    let gnu = build_run(
        &dir,
        "gnu",
        "gcc",
        "c",
        &["-std=gnu99", "-DEXACT=0"],
        values,
    );
    let cpp = build_run(
        &dir,
        "cpp",
        "g++",
        "cpp",
        &["-std=c++17", "-DEXACT=0"],
        values,
    );
    let (n, valid, all) = compare(&plain, &gnu, &what, order + 1);
    let (_, valid_cpp, all_cpp) = compare(&plain, &cpp, &what, order + 1);
    assert!(n > 0, "{what}: compared nothing");
    println!(
                "{what}: {n} coefficients, dispatched lanes in GNU C / C++17 vs plain ISO C: max rel. diff valid branches {valid:e} / {valid_cpp:e}, all finite {all:e} / {all_cpp:e}"
            );
    // Valid branches are accurate to VALID_TOL (1e-9); contraction moves them by far
    // less (observed about 1e-12 on random joints); the bound tested is VALID_TOL / 10.
    assert!(
        valid.max(valid_cpp) <= 1e-10,
        "{what}: {valid:e} {valid_cpp:e}"
    );
    // P_NO_DISPATCH: plain symbols, no ifunc; else the single call is an ifunc (the batch
    // chooses its lane width itself, by __builtin_cpu_supports).
    let syms = run(Command::new("nm").arg(dir.join("plain")));
    assert!(syms.lines().any(|l| l.ends_with(" T k_ik")), "{syms}");
    let syms = run(Command::new("nm").arg(dir.join("iso")));
    assert!(syms.lines().any(|l| l.ends_with(" i k_ik")), "{syms}");
    // GCC: the x86-64-v4, v3 and baseline copies behind it (the comparison above ran the
    // one this CPU selects).
    for copy in ["k_ik_v4", "k_ik_v3", "k_ik_base"] {
        assert!(
            syms.lines().any(|l| l.ends_with(&format!(" t {copy}"))),
            "{copy} missing: {syms}"
        );
    }
    assert!(syms.lines().any(|l| l.ends_with(" T k_ik_many")), "{syms}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The C batch on aarch64, run: the program above cross-compiled
/// (`aarch64-linux-gnu-gcc -static`, 2 NEON lanes, no dispatch on that architecture)
/// and run under user-mode emulation (`qemu-aarch64`, Debian package qemu-user; `.ci/run`
/// installs both when it can). In that build every batch item agrees with the single call
/// (status words identical, as above); against the x86-64 plain build, status words are
/// identical and valid coefficients within 1e-10 relative (the two C libraries' `atan2` and
/// `sqrt` may round differently). Without the cross compiler or the emulator the test says
/// so and checks nothing.
#[test]
fn neon_batch_runs_on_aarch64_and_agrees_with_x86_64() {
    let Some((cc, qemu)) = aarch64_tools() else {
        return;
    };
    // Order 3 in GCC's default mode (GNU C, a*b+c contracted into FMA, as users build),
    // order 2 with runtime axes in ISO C99 (no contraction).
    for (order, runtime, std) in [(3, false, "-std=gnu17"), (2, true, "-std=c99")] {
        let (dir, tag, values) = paper_header("aarch64", order, runtime);
        let values = values.as_str();
        let what = format!("order {order} {tag}, aarch64 {std}");
        let plain = build_run(
            &dir,
            "plain",
            "gcc",
            "c",
            &["-std=c99", "-DK_NO_DISPATCH", "-DK_NO_LANES", "-DEXACT=1"],
            values,
        );
        let neon = build_run_on(
            &dir,
            "neon",
            cc,
            Some(qemu),
            "c",
            &[std, "-static", "-DEXACT=0"],
            values,
        );
        let (n, valid, all) = compare(&plain, &neon, &what, order + 1);
        assert!(n > 0, "{what}: compared nothing");
        println!(
            "{what}: NEON batch under {qemu} vs x86-64 plain, {n} coefficients: max rel. diff valid branches {valid:e}, all finite {all:e}"
        );
        assert!(valid <= 1e-10, "{what}: {valid:e}");
        // The build ran the NEON lanes: two-lane multiplies in its batch.
        let dis = run(Command::new("aarch64-linux-gnu-objdump")
            .arg("-d")
            .arg(dir.join("neon")));
        let fmul = dis
            .lines()
            .filter(|l| l.contains("fmul\tv") && l.contains(".2d"))
            .count();
        assert!(fmul > 100, "{what}: {fmul} NEON multiplies");
        std::fs::remove_dir_all(&dir).ok();
    }
}
