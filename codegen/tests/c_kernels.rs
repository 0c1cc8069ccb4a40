//! The emitted C headers compile cleanly (gcc C99 pedantic, g++ C++17) and compute the
//! same numbers as the runtime's generic kernels, orders 0 to 6, constant and runtime axes.

mod common;
use common::*;
use hmd_codegen::{c_header, Axes};
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmd-codegen-{}-{name}", std::process::id()));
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

const DRIVER: &str = r#"
#include <stdio.h>
#define K_IMPLEMENTATION
#include "kernel.h"

static double read1(void) {
    double x = 0.0;
    if (scanf("%lf", &x) != 1) { fprintf(stderr, "bad input\n"); }
    return x;
}

int main(void) {
    int n = 0, i, c;
    static double axes[18], fk_joints[K_FK_JOINTS_LEN], fk_target[K_TARGET_LEN];
    static double target[K_TARGET_LEN], joints[K_JOINTS_LEN];
    uint32_t status[K_STATUS_LEN];
    if (scanf("%d", &n) != 1) return 1;
    for (c = 0; c < n; c++) {
        for (i = 0; i < 18; i++) axes[i] = read1();
        for (i = 0; i < K_FK_JOINTS_LEN; i++) fk_joints[i] = read1();
        for (i = 0; i < K_TARGET_LEN; i++) target[i] = read1();
        CALL_FK;
        CALL_IK;
        for (i = 0; i < K_TARGET_LEN; i++) printf("%.17g\n", fk_target[i]);
        for (i = 0; i < K_JOINTS_LEN; i++) printf("%.17g\n", joints[i]);
        printf("%u\n%u\n", (unsigned)status[0], (unsigned)status[1]);
    }
    return 0;
}
"#;

fn parse(s: &str) -> f64 {
    match s.trim() {
        "nan" | "-nan" => f64::NAN,
        t => t.parse().unwrap_or_else(|_| panic!("bad number {t:?}")),
    }
}

#[derive(Clone)]
struct Case {
    lines: [hmd_runtime::Line<f64>; 3],
    fk_joints: Vec<f64>,
    target: Vec<f64>,
    /// A target with a NaN, infinite or huge entry (`special_cases`): the status words
    /// must equal the runtime's, the joints only on valid branches (folded zeros of the
    /// algorithm, `x * 0 = 0`, may stand where the runtime has NaN).
    special: bool,
}

/// Compiles the driver for one header and checks it against the runtime on `cases`.
fn check(dir: &Path, order: usize, runtime: bool, cases: &[Case]) {
    let k = order + 1;
    let lines = cases[0].lines;
    let axes = if runtime {
        Axes::Runtime
    } else {
        Axes::Constant(lines)
    };
    let header = c_header(&spec(order, axes), "k").unwrap();
    let sub = dir.join(format!("o{order}{}", if runtime { "r" } else { "c" }));
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::write(sub.join("kernel.h"), &header).unwrap();
    std::fs::write(sub.join("main.c"), DRIVER).unwrap();
    let (fk, ik) = if runtime {
        (
            "k_fk(axes, fk_joints, fk_target)",
            "k_ik(axes, target, joints, status)",
        )
    } else {
        (
            "(void)axes; k_fk(fk_joints, fk_target)",
            "k_ik(target, joints, status)",
        )
    };
    let exe = sub.join("driver");
    // The single calls only: without the batch's SIMD lanes (three widths of three entry
    // points, most of the compile time). tests/c_batch.rs builds and runs the lanes,
    // c_headers_compile_cleanly_with_lanes checks their text at every order. And one copy
    // of each (no dispatch copies, most of the rest): the dispatched copies are built by
    // tests/c_batch.rs and tests/c_header_modes.rs, and compute the baseline copy's bits
    // (codegen-build-test/tests/dispatch.rs).
    run(Command::new("gcc")
        .args(common::STRICT_C99)
        .args(["-DK_NO_LANES", "-DK_NO_DISPATCH"])
        .arg(format!("-DCALL_FK={fk}"))
        .arg(format!("-DCALL_IK={ik}"))
        .arg("-I")
        .arg(&sub)
        .arg(sub.join("main.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm"));
    // The header as C++17, with the kernels instantiated through extern "C" pointers: the
    // same single calls as the C driver. With the lanes and the dispatch copies too, g++
    // took about 200 of this test's 300 CPU seconds (a 2 GHz Zen 1); they are compiled as
    // C++17 at order 1 in every mode by tests/c_header_modes.rs, and their text is checked
    // at orders 0 to 10 by c_headers_compile_cleanly_with_lanes.
    let axes_param = if runtime { "const double *, " } else { "" };
    let cpp = format!(
        "#define K_STATIC_INLINE\n#include \"kernel.h\"\n\
         extern \"C\" {{ typedef void ik_t({axes_param}const double *, double *, uint32_t *);\n\
         typedef void fk_t({axes_param}const double *, double *); }}\n\
         ik_t *use_ik() {{ return k_ik; }}\nfk_t *use_fk() {{ return k_fk; }}\n"
    );
    std::fs::write(sub.join("use.cpp"), cpp).unwrap();
    run(Command::new("g++")
        .args([
            "-std=c++17",
            "-Wall",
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

    let mut input = format!("{}\n", cases.len());
    for c in cases {
        for x in axes_flat(&c.lines)
            .iter()
            .chain(&c.fk_joints)
            .chain(&c.target)
        {
            input.push_str(&format!("{x:?}\n"));
        }
    }
    let text = run_with_input(None, &exe, &input);
    let mut vals = text.lines().map(parse);
    for (n, c) in cases.iter().enumerate() {
        let what = format!("C order {order} runtime_axes {runtime} case {n}");
        let fk_got: Vec<f64> = vals.by_ref().take(18 * k).collect();
        assert_close(
            &format!("{what} fk"),
            &fk_got,
            &runtime_fk(&c.lines, order, &c.fk_joints),
            1e-13,
            usize::MAX,
        );
        let ik_got: Vec<f64> = vals.by_ref().take(12 * k).collect();
        let status: Vec<u32> = vals.by_ref().take(2).map(|x| x as u32).collect();
        let (want, want_status) = runtime_ik(&c.lines, order, &c.target);
        assert_eq!(status, want_status.to_vec(), "{what}: status");
        if c.special {
            for (b, &s) in want_status.iter().enumerate() {
                if s == 15 {
                    let r = b * 6 * k..(b + 1) * 6 * k;
                    assert_close(
                        &format!("{what} ik"),
                        &ik_got[r.clone()],
                        &want[r],
                        1e-13,
                        k,
                    );
                }
            }
        } else {
            assert_close(&format!("{what} ik"), &ik_got, &want, 1e-13, k);
        }
    }
}

fn cases(order: usize, lines: [hmd_runtime::Line<f64>; 3], rng: &mut Rng) -> Vec<Case> {
    let k = order + 1;
    let mut cases = Vec::new();
    if order <= 3 {
        // The paper's target truncated to order `order` is a valid hyper-state of order `order`.
        let full = paper_target_flat();
        let target: Vec<f64> = full.chunks(4).flat_map(|part| part[..k].to_vec()).collect();
        cases.push(Case {
            lines,
            fk_joints: random_joints(rng, k),
            target,
            special: false,
        });
    }
    for _ in 0..4 {
        let joints = random_joints(rng, k);
        let target = runtime_fk(&lines, order, &joints);
        cases.push(Case {
            lines,
            fk_joints: random_joints(rng, k),
            target,
            special: false,
        });
    }
    cases
}

/// A valid case with one target entry replaced by NaN, an infinity or a huge value, at
/// entries spread over the rows, parts and coefficients: the status bound's maxima see
/// them (the emitters drop the NaN test of a max whose other operand is never NaN), and
/// with runtime axes nothing is folded, so the status words equal the runtime's.
fn special_cases(base: &Case) -> Vec<Case> {
    let len = base.target.len();
    let values = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e300,
        0.0,
    ];
    (0..values.len() * 3)
        .map(|i| {
            let mut c = base.clone();
            c.target[(i * 7 + i / values.len()) % len] = values[i % values.len()];
            c.special = true;
            c
        })
        .collect()
}

#[test]
fn c_headers_compile_and_match_runtime_orders_0_to_6() {
    let dir = tmp_dir("equiv");
    let paper = paper_lines();
    let mut jobs = Vec::new();
    let mut rng = Rng::new(0x9e37_79b9_7f4a_7c15);
    for order in 0..=6 {
        jobs.push((order, false, cases(order, paper, &mut rng)));
        // Runtime axes: the paper's lines and a random chain through the same kernel.
        let mut c = cases(order, paper, &mut rng);
        let other = random_lines(&mut rng);
        c.extend(cases(order, other, &mut rng).into_iter().filter(|_| true));
        c.extend(special_cases(&c[c.len() - 1]));
        jobs.push((order, true, c));
    }
    // Two worker threads (CI has two cores); the largest jobs first.
    jobs.reverse();
    let jobs = std::sync::Mutex::new(jobs);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let job = jobs.lock().unwrap().pop();
                match job {
                    Some((order, runtime, cases)) => check(&dir, order, runtime, &cases),
                    None => break,
                }
            });
        }
    });
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn c_axis_check_matches_chain3c_new() {
    let dir = tmp_dir("axes");
    let header = c_header(&spec(0, Axes::Runtime), "k").unwrap();
    std::fs::write(dir.join("kernel.h"), &header).unwrap();
    let main = r#"
#include <stdio.h>
#define K_IMPLEMENTATION
#include "kernel.h"
int main(void) {
    double axes[K_AXES_LEN];
    /* Joint hyper-states (order 0: angle, translation per joint) and their image. */
    const double joints_in[K_FK_JOINTS_LEN] = {0.3, 0.1, -0.7, 0.2, 1.1, -0.1};
    double target[K_TARGET_LEN], joints[K_JOINTS_LEN];
    uint32_t flags[1], status[K_STATUS_LEN];
    int i;
    for (;;) {
        for (i = 0; i < K_AXES_LEN; i++) if (scanf("%lf", &axes[i]) != 1) return 0;
        k_check_axes(axes, flags);
        k_fk(axes, joints_in, target);
        k_ik(axes, target, joints, status);
        printf("%u %u %u\n", (unsigned)flags[0], (unsigned)status[0], (unsigned)status[1]);
    }
}
"#;
    let cases = axes_cases(&mut Rng::new(6));
    let out = run_c_driver(&dir, main, &scanf_input(cases.iter().flatten()));
    let rows: Vec<Vec<u32>> = out
        .lines()
        .map(|l| l.split(' ').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), cases.len());
    let mut valid_chains_with_a_valid_branch = 0;
    for (a, row) in cases.iter().zip(rows) {
        assert_axes_flags(a, row[0]);
        // The IK's status carries the same conditions: axes that fail them never give a
        // valid branch, even on the forward kinematics of the same axes.
        let valid = row[1..].contains(&hmd_runtime::Status::VALID.0);
        if row[0] != hmd_runtime::AXES_VALID {
            assert!(
                !valid,
                "axes {a:?} (flags {}) gave status {:?}",
                row[0],
                &row[1..]
            );
        } else {
            valid_chains_with_a_valid_branch += valid as usize;
        }
    }
    assert!(valid_chains_with_a_valid_branch > 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn c_headers_compile_cleanly_with_lanes() {
    let dir = tmp_dir("high");
    for order in 0..=10 {
        for axes in [Axes::Constant(paper_lines()), Axes::Runtime] {
            let h = dir.join("kernel.h");
            std::fs::write(&h, c_header(&spec(order, axes), "k").unwrap()).unwrap();
            run(Command::new("gcc")
                .args([
                    "-std=c99",
                    "-Wall",
                    "-Wextra",
                    "-Wpedantic",
                    "-Werror",
                    "-fsyntax-only",
                    "-DK_IMPLEMENTATION",
                ])
                .arg(&h));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// After [`TRACKED_DRIVER_HEAD`]: n, then each target.
const TRACKED_DRIVER_MAIN: &str = r#"
int main(void) {
    int n = 0, i, c;
    if (scanf("%d", &n) != 1 || n > MAXN) return 1;
    for (c = 0; c < n; c++) {
        for (i = 0; i < K_TARGET_LEN; i++) {
            if (scanf("%lf", &target[c * K_TARGET_LEN + i]) != 1) return 1;
        }
    }
    solve_all(n);
    return 0;
}
"#;

/// `hmd emit-c --tracked`'s kernels for a chain of random lines, compiled with -Wall
/// -Werror: `k_ik_tracked` (the running error bound) equals the runtime's
/// `inverse_tracked_raw` (joints, status words, and the bound to rounding), and
/// `k_ik_tracked_many` gives the single calls' status words, their valid coefficients
/// within 1e-10 and bounds within 1e-6 relative. Order 2 without the lanes and the
/// dispatch copies (`-O1`: they are most of the compile time); order 1 with them; order 1
/// on aarch64 with its NEON lanes, cross-compiled and run under `qemu-aarch64` where the
/// tools are installed.
#[test]
fn ik_tracked_header_matches_the_runtime() {
    let dir = tmp_dir("tracked");
    check_c_tracked(&dir, 2, false, None);
    check_c_tracked(&dir, 1, true, None);
    match aarch64_tools() {
        Some(tools) => check_c_tracked(&dir, 1, true, Some(tools)),
        None => eprintln!("ik_tracked on aarch64 not run"),
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The runtime's `inverse_tracked_raw` of a target: joint coefficients (re then du per
/// joint), status words, bounds.
fn tracked_reference(
    chain: &hmd_runtime::Chain3C<f64>,
    k: usize,
    t: &[f64],
) -> (Vec<f64>, Vec<f64>, [f64; 2]) {
    use hmd_runtime::{Chain3C, DualTensor};
    fn of<const K: usize>(chain: &Chain3C<f64>, t: &[f64]) -> (Vec<f64>, Vec<f64>, [f64; 2]) {
        let want = chain.inverse_tracked_raw(&DualTensor::<f64, K>::from_flat(t).unwrap());
        let mut joints = Vec::new();
        for b in &want.joints {
            for h in b {
                joints.extend_from_slice(&h.re.c);
                joints.extend_from_slice(&h.du.c);
            }
        }
        (joints, want.status.to_vec(), want.error)
    }
    match k {
        2 => of::<2>(chain, t),
        3 => of::<3>(chain, t),
        _ => unreachable!("orders 1 and 2"),
    }
}

fn check_c_tracked(dir: &Path, order: usize, lanes: bool, cross: Option<(&str, &str)>) {
    use hmd_codegen::{c_header_with, EmitOptions};
    let k = order + 1;
    let mut rng = Rng::new(0x7ac4 + order as u64);
    let lines = random_lines(&mut rng);
    let chain = hmd_runtime::Chain3C::new(lines).unwrap();
    let header = c_header_with(
        &spec(order, Axes::Constant(lines)),
        "k",
        &EmitOptions {
            tracked: true,
            ..EmitOptions::default()
        },
    )
    .unwrap();
    assert!(
        header.contains("void k_ik_tracked(") && header.contains("void k_ik_tracked_many("),
        "no k_ik_tracked or k_ik_tracked_many in the header"
    );
    let sub = dir.join(format!(
        "o{order}{}{}",
        if lanes { "-lanes" } else { "" },
        if cross.is_some() { "-aarch64" } else { "" }
    ));
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::write(sub.join("kernel.h"), &header).unwrap();
    std::fs::write(
        sub.join("main.c"),
        [TRACKED_DRIVER_HEAD, TRACKED_DRIVER_MAIN].concat(),
    )
    .unwrap();
    let exe = sub.join("driver");
    let mut cc = Command::new(cross.map_or("gcc", |(cc, _)| cc));
    cc.args(cross.map(|_| "-static")).args(STRICT_C99).args([
        "-DCALL(t,j,s,e)=k_ik_tracked(t,j,s,e)",
        "-DCALL_MANY(n,t,j,s,e)=k_ik_tracked_many(n,t,j,s,e)",
    ]);
    if !lanes {
        // After STRICT_C99's -O2: the lanes and dispatch copies are most of the compile time.
        cc.args(["-O1", "-DK_NO_LANES", "-DK_NO_DISPATCH"]);
    }
    run(cc
        .arg("-I")
        .arg(&sub)
        .arg(sub.join("main.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm"));
    // 11 targets (one 8-lane block and a remainder): 9 reachable ones, and 2 that are
    // not valid (one reachable target scaled by 3 and by 0.1: not a rotation), so that
    // the batch's words are checked on rejected items too.
    let mut targets: Vec<Vec<f64>> = (0..9)
        .map(|_| runtime_fk(&lines, order, &random_joints(&mut rng, k)))
        .collect();
    for scale in [3.0, 0.1] {
        targets.push(targets[0].iter().map(|x| x * scale).collect());
    }
    let mut input = format!("{}\n", targets.len());
    for t in &targets {
        input.push_str(&scanf_input(t));
    }
    let text = run_with_input(cross.map(|(_, qemu)| qemu), &exe, &input);
    let mut vals = text.lines().map(parse);
    let what = format!(
        "C ik_tracked order {order} lanes {lanes}{}",
        if cross.is_some() { " on aarch64" } else { "" }
    );
    let nj = 12 * k;
    let words = |s: &[f64]| s.iter().map(|&x| x as u32).collect::<Vec<_>>();
    let mut valid = 0;
    let mut singles = Vec::new();
    for (n, t) in targets.iter().enumerate() {
        let (want_joints, want_status, want_error) = tracked_reference(&chain, k, t);
        let w = format!("{what} case {n}");
        let joints: Vec<f64> = vals.by_ref().take(nj).collect();
        let status: Vec<f64> = vals.by_ref().take(2).collect();
        // Status words identical; coefficients (and bounds) of the valid branches: a
        // rejected branch's numbers are not specified (the emitted code folds `x * 0` to
        // 0 where the runtime may meet an infinite x).
        hmd_test_kit::assert_batch_item(
            (&want_joints, &words(&want_status)),
            (&joints, &words(&status)),
            15,
            1e-13,
            &w,
        );
        let error: Vec<f64> = vals.by_ref().take(2).collect();
        for b in (0..2).filter(|&b| want_status[b] == 15.0) {
            let (g, e) = (error[b], want_error[b]);
            // gcc may contract a * b + c into fma (one rounding less): a few ulps.
            assert!(
                g == e || (g - e).abs() <= 1e-9 * e.abs(),
                "{w}: branch {b}: C {g:e}, runtime {e:e}"
            );
        }
        valid += want_status.iter().filter(|&&s| s == 15.0).count();
        singles.push((joints, status, error));
    }
    for (n, (joints, status, error)) in singles.iter().enumerate() {
        let w = format!("{what} batch case {n}");
        let bj: Vec<f64> = vals.by_ref().take(nj).collect();
        let bs: Vec<f64> = vals.by_ref().take(2).collect();
        hmd_test_kit::assert_batch_item(
            (joints, &words(status)),
            (&bj, &words(&bs)),
            15,
            1e-10,
            &w,
        );
        let be: Vec<f64> = vals.by_ref().take(2).collect();
        for (b, (g, e)) in be.iter().zip(error).enumerate() {
            assert!(
                status[b] != 15.0 || g == e || (g - e).abs() <= 1e-6 * e.abs(),
                "{w}: branch {b}: bound {g:e}, single call {e:e}"
            );
        }
    }
    assert!(vals.next().is_none(), "{what}: extra output");
    assert!(
        valid > 0,
        "{what}: no valid branch: the comparison proves nothing"
    );
    assert!(
        valid < 2 * targets.len(),
        "{what}: every branch valid: the rejected items are not checked"
    );
    eprintln!("{what}: {valid} valid branches of {}", 2 * targets.len());
}
