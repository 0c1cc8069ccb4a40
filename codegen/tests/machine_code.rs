//! Branch-free and allocation-free, shown on the machine code: the kernels compiled out of
//! line at -O2 -fno-math-errno contain no conditional jump and no call to an allocator.

mod common;
use common::*;
use hmd_codegen::{c_header, emit_c_fn, Axes, KernelSpec, ScalarType, Tracer};
use hmd_runtime::Real;
use std::path::PathBuf;
use std::process::Command;

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmd-codegen-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Compiles `source` at -O2 to an object file and returns `objdump -dr` of it.
fn disassemble(dir: &std::path::Path, name: &str, source: &str) -> String {
    disassemble_c(dir, name, source, &["-O2"])
}

/// [`disassemble`] with the optimization flags `flags`.
fn disassemble_c(dir: &std::path::Path, name: &str, source: &str, flags: &[&str]) -> String {
    let c = dir.join(format!("{name}.c"));
    let o = dir.join(format!("{name}.o"));
    std::fs::write(&c, source).unwrap();
    let out = Command::new("gcc")
        .args([
            "-std=c99",
            "-fno-math-errno",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-c",
        ])
        .args(flags)
        .arg(&c)
        .arg("-o")
        .arg(&o)
        .output()
        .expect("gcc runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    objdump(&o)
}

/// `objdump -dr` of the object file `o`.
fn objdump(o: &std::path::Path) -> String {
    let out = Command::new("objdump")
        .arg("-dr")
        .arg(o)
        .output()
        .expect("objdump runs");
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

/// Compiles the Rust library `source` at `opt-level={opt}` (with this test's
/// `hmd_runtime` when `runtime`) to an object file and returns `objdump -dr` of it.
fn disassemble_rust(
    dir: &std::path::Path,
    name: &str,
    source: &str,
    opt: &str,
    runtime: bool,
) -> String {
    let rs = dir.join(format!("{name}.rs"));
    let obj = dir.join(format!("{name}.o"));
    std::fs::write(&rs, source).unwrap();
    let mut cmd = Command::new("rustc");
    cmd.args(["--edition", "2021", "--crate-type=lib", "-C"])
        .arg(format!("opt-level={opt}"))
        .args(["--emit=obj", "-o"])
        .arg(&obj);
    if runtime {
        let (deps, rlib) = runtime_rlib();
        cmd.arg("-L")
            .arg(format!("dependency={}", deps.display()))
            .arg("--extern")
            .arg(format!("hmd_runtime={}", rlib.display()));
    }
    let out = cmd.arg(&rs).output().expect("rustc runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    objdump(&obj)
}

/// Asserts no conditional jump and no allocator reference; returns (instructions, calls).
fn check_straight_line(what: &str, asm: &str) -> (usize, Vec<String>) {
    let d = hmd_test_kit::straight_line::disassembly_violations(asm);
    assert!(d.violations.is_empty(), "{what}: {:#?}", d.violations);
    assert!(
        d.instructions > 50,
        "{what}: the disassembly looks empty ({} instructions)",
        d.instructions
    );
    (d.instructions, d.calls)
}

#[test]
fn paper_kernels_have_no_branches_and_no_allocation() {
    let dir = tmp_dir("objdump");
    // -O2, and -O3 (what the cc crate builds in release) for the order-3 kernels.
    for (tag, order, axes, opt) in [
        ("c3", 3, Axes::Constant(paper_lines()), "-O2"),
        ("c3", 3, Axes::Constant(paper_lines()), "-O3"),
        ("r2", 2, Axes::Runtime, "-O2"),
    ] {
        let header = c_header(&spec(order, axes), "k").unwrap();
        std::fs::write(dir.join(format!("k_{tag}.h")), &header).unwrap();
        let (ik_args, fk_args, ik_call, fk_call) = if axes == Axes::Runtime {
            (
                "const double *a, const double *t, double *j, uint32_t *s",
                "const double *a, const double *j, double *t",
                "k_ik(a, t, j, s)",
                "k_fk(a, j, t)",
            )
        } else {
            (
                "const double *t, double *j, uint32_t *s",
                "const double *j, double *t",
                "k_ik(t, j, s)",
                "k_fk(j, t)",
            )
        };
        let src = format!(
            "#define K_STATIC_INLINE\n#include \"k_{tag}.h\"\n\
             __attribute__((noinline)) void ik_out_of_line({ik_args}) {{ {ik_call}; }}\n\
             __attribute__((noinline)) void fk_out_of_line({fk_args}) {{ {fk_call}; }}\n"
        );
        let whole = disassemble_c(&dir, &format!("w_{tag}{opt}"), &src, &[opt]);
        // The single-call kernels, each instruction-set copy of them (the ifunc resolvers,
        // `_resolve`, that pick one test cpuid); the batch entry points in the same object loop over
        // the items by design.
        let asm = hmd_test_kit::straight_line::functions(&whole, |s| {
            (s.starts_with("k_ik") || s.starts_with("k_fk"))
                && !s.contains("_many")
                && !s.contains("_resolve")
        });
        assert!(asm.contains("<k_ik") && asm.contains("<k_fk"), "{whole}");
        let (n, calls) = check_straight_line(&format!("{tag} {opt}"), &asm);
        // Calls may go only to libm's elementary functions (or the kernels themselves);
        // fmax/fmin are the kernels' SSE2 helpers, inlined (glibc's fmax was a call: 157
        // of them in the order-3 IK).
        for c in &calls {
            let ok =
                ["sin", "cos", "sincos", "atan2", "sqrt", "k_ik", "k_fk"].contains(&c.as_str());
            assert!(ok, "{tag}: unexpected call to {c}");
        }
        assert!(
            calls.iter().any(|c| c == "atan2"),
            "{tag}: atan2 calls expected"
        );
        let distinct: std::collections::BTreeSet<&String> = calls.iter().collect();
        eprintln!(
            "{tag}: {n} instructions, {} calls to {distinct:?}",
            calls.len()
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn opw_kernels_have_no_branches_and_no_allocation() {
    let dir = tmp_dir("objdump-opw");
    for (tag, order, axes, opt) in [
        ("opw3", 3, Axes::Opw(kuka_opw()), "-O2"),
        ("opw3", 3, Axes::Opw(kuka_opw()), "-O3"),
        ("opwr1", 1, Axes::OpwRuntime, "-O2"),
    ] {
        let header = c_header(&spec(order, axes), "k").unwrap();
        std::fs::write(dir.join(format!("k_{tag}.h")), &header).unwrap();
        let (ik_args, fk_args, err_args, ik_call, fk_call, err_call) = if axes == Axes::OpwRuntime {
            (
                "const double *p, const double *t, double *j, uint32_t *s",
                "const double *p, const double *j, double *t",
                "const double *p, const double *t, double *e",
                "k_ik(p, t, j, s)",
                "k_fk(p, j, t)",
                "k_ik_error(p, t, e)",
            )
        } else {
            (
                "const double *t, double *j, uint32_t *s",
                "const double *j, double *t",
                "const double *t, double *e",
                "k_ik(t, j, s)",
                "k_fk(j, t)",
                "k_ik_error(t, e)",
            )
        };
        let src = format!(
            "#define K_STATIC_INLINE\n#include \"k_{tag}.h\"\n\
             __attribute__((noinline)) void ik_out_of_line({ik_args}) {{ {ik_call}; }}\n\
             __attribute__((noinline)) void fk_out_of_line({fk_args}) {{ {fk_call}; }}\n\
             __attribute__((noinline)) void err_out_of_line({err_args}) {{ {err_call}; }}\n"
        );
        let whole = disassemble_c(&dir, &format!("w_{tag}{opt}"), &src, &[opt]);
        let asm = hmd_test_kit::straight_line::functions(&whole, |s| {
            (s.starts_with("k_ik") || s.starts_with("k_fk"))
                && !s.contains("_many")
                && !s.contains("_resolve")
        });
        assert!(
            asm.contains("<k_ik") && asm.contains("<k_fk") && asm.contains("<k_ik_error"),
            "{whole}"
        );
        let (n, calls) = check_straight_line(&format!("{tag} {opt}"), &asm);
        for c in &calls {
            let ok =
                ["sin", "cos", "sincos", "atan2", "sqrt", "k_ik", "k_fk"].contains(&c.as_str());
            assert!(ok, "{tag}: unexpected call to {c}");
        }
        assert!(
            calls.iter().any(|c| c == "atan2"),
            "{tag}: atan2 calls expected"
        );
        let distinct: std::collections::BTreeSet<&String> = calls.iter().collect();
        eprintln!(
            "{tag}: {n} instructions, {} calls to {distinct:?}",
            calls.len()
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn comparisons_finite_and_select_compile_branch_free() {
    let mut t = Tracer::new().unwrap();
    let x = t.input_array("x", 3);
    let lt = x[0].lt_flag(x[1]);
    let le = x[1].le_flag(x[2]);
    let fin = (x[0] * x[2]).finite_flag();
    let sel = (lt * le).select(x[0], x[2] * x[1]);
    let mx = x[0].max(x[1]).min(x[2]);
    t.output("y", ScalarType::F64, &[lt, le, fin, sel, mx]);
    t.output("s", ScalarType::U32, &[lt + le * f64_(2.0)]);
    let kernel = t.finish();
    let f = emit_c_fn(&kernel, "flags", "").unwrap();
    let src = format!(
        "#include <math.h>\n#include <stdint.h>\n{f}\n\
         __attribute__((noinline)) void out_of_line(const double *x, double *y, uint32_t *s) {{ flags(x, y, s); }}\n\
         __attribute__((noinline)) double pad(double a) {{ return a * 3.0 + 1.0; }}\n"
    );
    let dir = tmp_dir("flags");
    let asm = disassemble(&dir, "flags", &src);
    let lines: Vec<&str> = asm.lines().collect();
    // The function is small: check it without the >50-instruction guard.
    for line in &lines {
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() >= 3 {
            let m = fields[2].split_whitespace().next().unwrap_or("");
            assert!(
                !(m.starts_with('j') && m != "jmp"),
                "conditional jump: {line}"
            );
        }
    }
    assert!(asm.contains("out_of_line"));
    std::fs::remove_dir_all(&dir).ok();
}

fn f64_(x: f64) -> hmd_codegen::Sym {
    hmd_codegen::Sym::from_f64(x)
}

/// The folder of this test's dependencies and the newest `hmd_runtime` rlib in it (the
/// emitted Rust names `::hmd_runtime` for its batch length errors).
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

#[test]
fn generated_rust_has_no_branches_and_no_allocation() {
    let dir = tmp_dir("rust-objdump");
    // opt-level 2, and 3 (cargo's release profile). At opt-level 3 LLVM vectorizes the
    // OPW kernels' status comparisons; their flags that only status words read stay
    // `bool`s, or it would turn some into jumps (10 in the KR6's order-0 AVX2 copy).
    // Order 2, and 0 for the KR6 at opt-level 3 (where the jumps were most). The 3C
    // status words are integer words of their flags (`Graph::bit_word`): read as floats,
    // the FINITE flags jumped at order 0 and opt-level 3 (f64 runtime axes: 1 jump; f32:
    // 1 with constant axes, 3 with runtime axes).
    let f64 = ScalarType::F64;
    let f32 = ScalarType::F32;
    for (tag, axes, order, opt, scalar) in [
        ("c", Axes::Constant(paper_lines()), 2, "2", f64),
        ("c3", Axes::Constant(paper_lines()), 2, "3", f64),
        ("r", Axes::Runtime, 2, "2", f64),
        ("r3", Axes::Runtime, 2, "3", f64),
        ("r03", Axes::Runtime, 0, "3", f64),
        ("cf03", Axes::Constant(paper_lines()), 0, "3", f32),
        ("rf03", Axes::Runtime, 0, "3", f32),
        ("opw", Axes::Opw(kuka_opw()), 2, "2", f64),
        ("opw3", Axes::Opw(kuka_opw()), 0, "3", f64),
        ("opwr", Axes::OpwRuntime, 2, "2", f64),
        ("opwr3", Axes::OpwRuntime, 2, "3", f64),
    ] {
        let spec = KernelSpec {
            scalar,
            ..spec(order, axes)
        };
        let src = hmd_codegen::rust_source(&spec).unwrap();
        let whole = disassemble_rust(&dir, &format!("k{tag}"), &src, opt, true);
        if scalar == f32 {
            // f32 kernels have one copy of each single call (no x86-64-v3/v4 copies).
            let asm = hmd_test_kit::straight_line::functions(&whole, |s| {
                s.contains("ik_flat") || s.contains("fk_flat")
            });
            assert!(asm.contains("ik_flat") && asm.contains("fk_flat"), "{tag}");
            let (n, _) = check_straight_line(tag, &asm);
            eprintln!("Rust {tag}: {n} instructions");
            continue;
        }
        // The single-call kernels' AVX2 + FMA and AVX-512 copies (`__ik_flat_v3`,
        // `__ik_flat_v4`: the whole body); the batch entry points loop over the items by
        // design.
        let copy = |s: &str| s.contains("_flat_v3") || s.contains("_flat_v4");
        let asm = hmd_test_kit::straight_line::functions(&whole, copy);
        assert!(
            asm.contains("_flat_v4"),
            "{tag}: the AVX-512 copies are emitted"
        );
        assert!(
            whole.contains("ik_many"),
            "{tag}: the batch entry point is emitted"
        );
        let (n, _) = check_straight_line(tag, &asm);
        // The dispatchers (`ik_flat`: the level tests, then the baseline body inlined):
        // their only conditional jumps are the level tests' (detected yet? >= 4? >= 3?),
        // in the first instructions.
        let dispatchers = hmd_test_kit::straight_line::functions(&whole, |s| {
            s.contains("_flat") && !copy(s) && !s.contains("_flat_body") && !s.contains("_lanes")
        });
        let d = hmd_test_kit::straight_line::disassembly_violations(&dispatchers);
        let dispatch_count = dispatchers.matches(">:\n").count().max(1);
        assert!(
            d.violations.len() <= 3 * dispatch_count
                && d.violations.iter().all(|v| {
                    let addr = v.trim_start_matches("conditional jump:").trim();
                    let addr = addr.split(':').next().unwrap_or("").trim();
                    u64::from_str_radix(addr, 16).is_ok_and(|a| a < 0x80)
                }),
            "{tag}: dispatchers branch only on the CPU level, first: {:#?}",
            d.violations
        );
        assert!(
            d.instructions > n / 2,
            "{tag}: the baseline body is in the dispatcher"
        );
        for line in asm.lines().filter(|l| l.contains("R_X86_64_")) {
            assert!(
                !line.contains("alloc") && !line.contains("panic"),
                "{tag}: {line}"
            );
        }
        assert!(asm.contains("ik_flat_v3") && asm.contains("fk_flat_v3"));
        eprintln!("Rust {tag}: {n} instructions");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A small deterministic generator (64-bit LCG): the same kernels on every run.
struct Lcg(u64);

impl Lcg {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 33) % n as u64) as usize
    }
}

/// Random traced kernels of 20 operations on 4 inputs: the first `plain` of them use what
/// `#[hmd_macros::kernel]` functions can (`max`, `min`, `abs`, `sqrt`, `atan2`, arithmetic,
/// constants), the rest also comparisons, finiteness flags and selects on products of
/// flags, as a tracing library user can.
fn random_kernels(count: usize, plain: usize) -> Vec<hmd_codegen::Kernel> {
    let mut rng = Lcg(12345);
    (0..count)
        .map(|k| {
            let mut t = Tracer::new().unwrap();
            let x = t.input_array("x", 4);
            let mut vals = x.to_vec();
            for _ in 0..20 {
                let a = vals[rng.below(vals.len())];
                let b = vals[rng.below(vals.len())];
                let c = f64_([0.5, -1.0, 2.0, 1e-9][rng.below(4)]);
                let v = match rng.below(if k < plain { 10 } else { 14 }) {
                    0 => a.min(b),
                    1 => a.max(b),
                    2 => a.abs().max(c),
                    3 => a.min(c),
                    4 => a * b + c,
                    5 => a.sqrt(),
                    6 => a.atan2(b),
                    7 => a / b,
                    8 => a.max(b).min(c),
                    9 => a - b,
                    10 => a.lt_flag(b),
                    11 => a.le_flag(c) * b.finite_flag(),
                    12 => (a.lt_flag(b) * b.le_flag(c)).select(a, b),
                    _ => a.select(b, c),
                };
                vals.push(v);
            }
            t.output("y", ScalarType::F64, &vals[vals.len() - 6..]);
            t.finish()
        })
        .collect()
}

/// `max`/`min` (NaN rule) and selects in the Rust of `emit_rust_fn` (what
/// `#[hmd_macros::kernel]` expands) and in the C of `emit_c_fn` compile without a
/// conditional jump: 60 random kernels, each compiled out of line at baseline x86-64, with
/// AVX2 + FMA and with AVX-512 (`#[target_feature]` wrappers; GCC's `-march`), at
/// `opt-level` 2 and 3 (`-O2`, `-O3`). With `f64::max` spelled plainly, rustc made 56
/// conditional jumps of these kernels (NaN tests of shared operands, selects on combined
/// flags), GCC none.
#[test]
fn random_kernels_compile_branch_free_in_rust_and_c() {
    let kernels = random_kernels(60, 30);
    let levels = [
        ("base", ""),
        ("v3", "#[target_feature(enable = \"avx2,fma\")]"),
        (
            "v4",
            "#[target_feature(enable = \"avx2,fma,avx512f,avx512dq,avx512vl,avx512bw\")]",
        ),
    ];
    let mut rs = String::new();
    let mut c = String::from("#include <math.h>\n#include <stdint.h>\n");
    for (k, kernel) in kernels.iter().enumerate() {
        rs.push_str(
            &hmd_codegen::emit_rust_fn(kernel, &format!("k{k}"))
                .unwrap()
                .to_string(),
        );
        for (level, attr) in levels {
            rs.push_str(&format!(
                "\n{attr} #[inline(never)] pub fn {level}_{k}(x: &[f64; 4], y: &mut [f64; 6]) {{ k{k}(x, y) }}\n"
            ));
        }
        c.push_str(&emit_c_fn(kernel, &format!("k{k}"), "").unwrap());
        c.push_str(&format!(
            "\n__attribute__((noinline)) void out_{k}(const double *x, double *y) {{ k{k}(x, y); }}\n"
        ));
    }
    let dir = tmp_dir("random-kernels");
    for opt in ["2", "3"] {
        let whole = disassemble_rust(&dir, &format!("k{opt}"), &rs, opt, false);
        for (level, _) in levels {
            let asm = hmd_test_kit::straight_line::functions(&whole, |s| {
                s.contains(&format!("{level}_"))
            });
            let d = hmd_test_kit::straight_line::disassembly_violations(&asm);
            assert!(
                d.instructions > 300,
                "Rust {level} -O{opt}: the disassembly looks empty ({} instructions)",
                d.instructions
            );
            assert!(
                d.violations.is_empty(),
                "Rust {level} -O{opt}: {:#?}",
                d.violations
            );
        }
    }
    for flags in [
        &["-O2"][..],
        &["-O2", "-march=x86-64-v3"],
        &["-O3", "-march=x86-64-v4"],
    ] {
        let asm = disassemble_c(&dir, "kc", &c, flags);
        let d = hmd_test_kit::straight_line::disassembly_violations(&asm);
        assert!(
            d.instructions > 300,
            "C {flags:?}: the disassembly looks empty"
        );
        assert!(d.violations.is_empty(), "C {flags:?}: {:#?}", d.violations);
    }
    std::fs::remove_dir_all(&dir).ok();
}
