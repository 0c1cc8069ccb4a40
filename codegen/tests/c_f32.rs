//! Single-precision (`float`) C kernels: the headers compile cleanly (gcc C99 pedantic,
//! g++ C++17), and on random reachable targets every branch the f32 kernel reports valid
//! is within `VALID_TOL_F32 * max(1, |x|)` of the f64 runtime's solution for the same
//! (f32-rounded) target and axes.
//!
//! The measured table of README.md ("Single precision") is printed by
//! `cargo test -p hmd-codegen --release --test c_f32 -- --ignored --nocapture f32_error_table`.

mod common;
use common::*;
use hmd_codegen::{c_header, with_order, Axes, KernelSpec, ScalarType, WithOrder};
use hmd_runtime::{Chain3C, DualTensor, Line, VALID_TOL, VALID_TOL_F32};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmd-codegen-f32-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(cmd: &mut Command, stdin: &str) -> String {
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    // Written from a thread: the child's output could fill its pipe before it has read
    // all of its input.
    let mut pipe = child.stdin.take().unwrap();
    let input = stdin.to_string();
    let writer = std::thread::spawn(move || pipe.write_all(input.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

const C99: &[&str] = &["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror"];
const CXX17: &[&str] = &["-std=c++17", "-Wall", "-Wextra", "-Wpedantic", "-Werror"];

fn f32_spec(order: usize, axes: Axes) -> KernelSpec {
    KernelSpec {
        scalar: ScalarType::F32,
        ..spec(order, axes)
    }
}

#[test]
fn f32_headers_compile_as_strict_c99_and_cpp17() {
    let dir = tmp_dir("strict");
    for (order, axes) in [
        (0, Axes::Constant(paper_lines())),
        (2, Axes::Runtime),
        (3, Axes::Constant(paper_lines())),
    ] {
        let h = c_header(&f32_spec(order, axes), "k").unwrap();
        assert!(
            !h.contains("double") || h.matches("double").count() == 1,
            "{h}"
        );
        assert!(h.contains("sqrtf(") && h.contains("atan2f(") && h.contains("const float t"));
        assert!(
            !hmd_test_kit::calls_c_function(&h, "sqrt")
                && !hmd_test_kit::calls_c_function(&h, "atan2"),
            "a double function"
        );
        std::fs::write(dir.join("kernel.h"), &h).unwrap();
        // The implementation compiled (-O1), the static-inline mode checked by the front end
        // (-Wdouble-promotion is a front-end warning): the two modes differ only in the
        // linkage macro before each function, and compiling the bodies a second time took
        // about 40 % of this test.
        for (mode, compile) in [("K_IMPLEMENTATION", true), ("K_STATIC_INLINE", false)] {
            let src = format!("#define {mode}\n#include \"kernel.h\"\nint k_unused;\n");
            for (flags, ext, cc) in [(C99, "c", "gcc"), (CXX17, "cpp", "g++")] {
                let f = dir.join(format!("t.{ext}"));
                std::fs::write(&f, &src).unwrap();
                let mut cmd = Command::new(cc);
                cmd.args(flags).arg("-Wdouble-promotion").arg(&f);
                if compile {
                    cmd.args(["-O1", "-c", "-o"]).arg(dir.join("t.o"));
                } else {
                    cmd.arg("-fsyntax-only");
                }
                run(&mut cmd, "");
            }
        }
    }
}

const DRIVER: &str = r#"
#include <stdio.h>
#define K_IMPLEMENTATION
#include "kernel.h"

static float read1(void) {
    double x = 0.0;
    if (scanf("%lf", &x) != 1) { fprintf(stderr, "bad input\n"); }
    return (float)x;
}

int main(void) {
    int n = 0, i, c;
    static float target[K_TARGET_LEN], joints[K_JOINTS_LEN], error[K_ERROR_LEN];
    uint32_t status[K_STATUS_LEN];
#ifdef K_AXES_LEN
    static float axes[K_AXES_LEN];
#endif
    if (scanf("%d", &n) != 1) return 1;
    for (c = 0; c < n; c++) {
#ifdef K_AXES_LEN
        for (i = 0; i < K_AXES_LEN; i++) axes[i] = read1();
        for (i = 0; i < K_TARGET_LEN; i++) target[i] = read1();
        k_ik(axes, target, joints, status);
        k_ik_error(axes, target, error);
#else
        for (i = 0; i < K_TARGET_LEN; i++) target[i] = read1();
        k_ik(target, joints, status);
        k_ik_error(target, error);
#endif
        for (i = 0; i < K_JOINTS_LEN; i++) printf("%.9g\n", (double)joints[i]);
        printf("%u\n%u\n", (unsigned)status[0], (unsigned)status[1]);
        printf("%.9g\n%.9g\n", (double)error[0], (double)error[1]);
    }
    return 0;
}
"#;

fn parse(s: &str) -> f64 {
    match s.trim() {
        "nan" | "-nan" => f64::NAN,
        "inf" => f64::INFINITY,
        "-inf" => f64::NEG_INFINITY,
        t => t.parse().unwrap_or_else(|_| panic!("bad number {t:?}")),
    }
}

/// One target as the f32 kernel sees it: axes and target rounded to f32 (held as f64).
struct Case {
    lines: [Line<f64>; 3],
    target: Vec<f64>,
}

/// One branch: f32 kernel against the f64 runtime.
struct Outcome {
    f32_valid: bool,
    f64_valid: bool,
    f32_estimate: f64,
    /// `|x32 - x64| / max(1, |x64|)` per coefficient.
    rel: Vec<f64>,
}

fn round32(x: f64) -> f64 {
    x as f32 as f64
}

/// f64 runtime on exactly the kernel's inputs: `(joints, status, error)` per case.
struct Reference<'a>(&'a Case);

impl WithOrder for Reference<'_> {
    type Output = (Vec<f64>, [u32; 2], [f64; 2]);
    fn call<const K: usize>(self) -> Self::Output {
        // The kernel's lines, rounded to f32, made unit lines again for the f64 inverse.
        let lines = self.0.lines.map(|l| {
            let (u, m) = hmd_test_kit::unit_line(l.direction(), l.moment());
            Line::new_unchecked(u, m)
        });
        let chain = Chain3C::new_unchecked(lines);
        let t = DualTensor::<f64, K>::from_flat(&self.0.target).unwrap();
        let raw = chain.inverse_raw(&t);
        let mut j = Vec::new();
        for b in &raw.joints {
            for h in b {
                j.extend_from_slice(&h.re.c);
                j.extend_from_slice(&h.du.c);
            }
        }
        (j, raw.status_bits(), raw.error)
    }
}

/// Random reachable targets (forward kinematics of random joints, coefficient `k`
/// uniform in `+-1.5 sigma^k`: time scale `sigma`) of random chains (runtime axes) or of
/// the paper's arm, rounded to f32.
fn cases(order: usize, runtime: bool, n: usize, sigma: f64, rng: &mut Rng) -> Vec<Case> {
    (0..n)
        .map(|_| {
            let lines = if runtime {
                random_lines(rng)
            } else {
                paper_lines()
            };
            let k = order + 1;
            let mut joints = random_joints(rng, k);
            for (i, x) in joints.iter_mut().enumerate() {
                *x *= sigma.powi((i % k) as i32);
            }
            let target = runtime_fk(&lines, order, &joints);
            let lines = if runtime {
                lines.map(|l| {
                    Line::new_unchecked(l.direction().map(round32), l.moment().map(round32))
                })
            } else {
                // Constant axes are folded in double: the kernel computes with them.
                lines
            };
            Case {
                lines,
                target: target.into_iter().map(round32).collect(),
            }
        })
        .collect()
}

/// Compiles the f32 kernel of `order` and runs it on `cases`.
fn outcomes(dir: &Path, order: usize, runtime: bool, cases: &[Case]) -> Vec<Outcome> {
    let k = order + 1;
    let axes = if runtime {
        Axes::Runtime
    } else {
        Axes::Constant(paper_lines())
    };
    let header = c_header(&f32_spec(order, axes), "k").unwrap();
    std::fs::write(dir.join("kernel.h"), header).unwrap();
    std::fs::write(dir.join("driver.c"), DRIVER).unwrap();
    let exe = dir.join(format!("driver{order}{runtime}"));
    let mut cc = Command::new("gcc");
    // The driver makes single calls only: without the SIMD lanes and the dispatch copies,
    // which f32_headers_compile_as_strict_c99_and_cpp17 compiles, and which took most of
    // this compile's time.
    cc.args(C99)
        .args(["-O1", "-DK_NO_LANES", "-DK_NO_DISPATCH", "-o"])
        .arg(&exe)
        .arg(dir.join("driver.c"))
        .arg("-lm");
    run(&mut cc, "");
    let mut input = format!("{}\n", cases.len());
    for c in cases {
        if runtime {
            for x in axes_flat(&c.lines) {
                input.push_str(&format!("{x:e}\n"));
            }
        }
        for x in &c.target {
            input.push_str(&format!("{x:e}\n"));
        }
    }
    let out = run(&mut Command::new(&exe), &input);
    let vals: Vec<f64> = out.lines().map(parse).collect();
    let per = 12 * k + 4;
    assert_eq!(vals.len(), per * cases.len());
    let mut res = Vec::new();
    for (c, v) in cases.iter().zip(vals.chunks(per)) {
        let (j64, s64, _) = with_order(order, Reference(c)).unwrap();
        let (j32, s32, e32) = (&v[..12 * k], &v[12 * k..12 * k + 2], &v[12 * k + 2..]);
        for b in 0..2 {
            let r = b * 6 * k..(b + 1) * 6 * k;
            res.push(Outcome {
                f32_valid: s32[b] == 15.0,
                f64_valid: s64[b] == 15,
                f32_estimate: e32[b],
                rel: j32[r.clone()]
                    .iter()
                    .zip(&j64[r])
                    .map(|(a, w)| (a - w).abs() / w.abs().max(1.0))
                    .collect(),
            });
        }
    }
    res
}

#[test]
fn f32_c_kernels_are_accurate_where_valid() {
    let dir = tmp_dir("accuracy");
    let mut rng = Rng::new(0x5f32);
    let mut total_valid = 0;
    for (order, runtime) in [(0, true), (1, true), (2, true), (3, false), (3, true)] {
        let cs = cases(order, runtime, 40, 0.5, &mut rng);
        let res = outcomes(&dir, order, runtime, &cs);
        let mut valid = 0;
        for (i, o) in res.iter().enumerate() {
            if !o.f32_valid {
                continue;
            }
            valid += 1;
            // The f32 bound (f32 eps, VALID_TOL_F32) is far stricter in conditioning than
            // the f64 one, so the reference is itself valid, i.e. accurate to VALID_TOL.
            assert!(o.f64_valid, "order {order} case {i}: f32 valid, f64 not");
            assert!(
                o.f32_estimate <= VALID_TOL_F32,
                "estimate {}",
                o.f32_estimate
            );
            let worst = o.rel.iter().cloned().fold(0.0, f64::max);
            assert!(
                worst <= VALID_TOL_F32 - VALID_TOL,
                "order {order} runtime {runtime} case {i} branch {}: f32 valid but off by {worst:e}",
                i % 2
            );
        }
        // Most random targets of a random chain are well conditioned at low order.
        eprintln!(
            "order {order} runtime {runtime}: {valid} of {} valid",
            res.len()
        );
        assert!(
            valid * 4 >= res.len(),
            "order {order}: only {valid} of {} branches valid in f32",
            res.len()
        );
        total_valid += valid;
    }
    assert!(total_valid > 200);
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// The README table: f32 kernel against the f64 runtime per order and branch.
#[test]
#[ignore = "long (compiles the f32 kernels of orders 0-8): run with --ignored --nocapture"]
fn f32_error_table() {
    let dir = tmp_dir("table");
    let mut rng = Rng::new(0x7ab1e);
    let n = 500;
    let sigma: f64 = std::env::var("HMD_SIGMA").map_or(1.0, |s| s.parse().unwrap());
    println!("time scale sigma = {sigma}, {n} targets per order, random chains (runtime axes)\n");
    println!(
        "| order | branch | f64-valid branches | f32-valid (of those) | median | p99 | max | max where f32-valid |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for order in 0..=8 {
        let cs = cases(order, true, n, sigma, &mut rng);
        let res = outcomes(&dir, order, true, &cs);
        for b in 0..2 {
            let mut rel = Vec::new();
            let (mut n64, mut n32, mut worst32) = (0, 0, 0.0f64);
            for o in res.iter().skip(b).step_by(2).filter(|o| o.f64_valid) {
                n64 += 1;
                rel.extend_from_slice(&o.rel);
                if o.f32_valid {
                    n32 += 1;
                    worst32 = o.rel.iter().cloned().fold(worst32, f64::max);
                }
            }
            let (med, p99, max) = (
                quantile(&mut rel, 0.5),
                quantile(&mut rel, 0.99),
                quantile(&mut rel, 1.0),
            );
            println!(
                "| {order} | {b} | {n64} | {n32} ({:.0}%) | {med:.1e} | {p99:.1e} | {max:.1e} | {worst32:.1e} |",
                100.0 * n32 as f64 / n64.max(1) as f64
            );
        }
    }
}
