//! Branch-free and allocation-free, shown on the machine code: the kernels compiled out of
//! line at -O2 -fno-math-errno contain no conditional jump and no call to an allocator.

mod common;
use common::*;
use hmd_codegen::{c_header, emit_c_fn, Axes, ScalarType, Tracer};
use hmd_runtime::Real;
use std::path::PathBuf;
use std::process::Command;

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmd-codegen-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Compiles `source` to an object file and returns `objdump -dr` of it.
fn disassemble(dir: &std::path::Path, name: &str, source: &str) -> String {
    let c = dir.join(format!("{name}.c"));
    let o = dir.join(format!("{name}.o"));
    std::fs::write(&c, source).unwrap();
    let out = Command::new("gcc")
        .args([
            "-std=c99",
            "-O2",
            "-fno-math-errno",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-c",
        ])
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
    let out = Command::new("objdump")
        .arg("-dr")
        .arg(&o)
        .output()
        .expect("objdump runs");
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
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
    for (tag, order, axes) in [
        ("c3", 3, Axes::Constant(paper_lines())),
        ("r2", 2, Axes::Runtime),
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
        let whole = disassemble(&dir, &format!("w_{tag}"), &src);
        // The single-call kernels, each instruction-set copy of them (the ifunc resolvers,
        // `_resolve`, that pick one test cpuid); the batch entry points in the same object loop over
        // the items by design.
        let asm = hmd_test_kit::straight_line::functions(&whole, |s| {
            (s.starts_with("k_ik") || s.starts_with("k_fk"))
                && !s.contains("_many")
                && !s.contains("_resolve")
        });
        assert!(asm.contains("<k_ik") && asm.contains("<k_fk"), "{whole}");
        let (n, calls) = check_straight_line(tag, &asm);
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
    for (tag, order, axes) in [
        ("opw3", 3, Axes::Opw(kuka_opw())),
        ("opwr1", 1, Axes::OpwRuntime),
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
        let whole = disassemble(&dir, &format!("w_{tag}"), &src);
        let asm = hmd_test_kit::straight_line::functions(&whole, |s| {
            (s.starts_with("k_ik") || s.starts_with("k_fk"))
                && !s.contains("_many")
                && !s.contains("_resolve")
        });
        assert!(
            asm.contains("<k_ik") && asm.contains("<k_fk") && asm.contains("<k_ik_error"),
            "{whole}"
        );
        let (n, calls) = check_straight_line(tag, &asm);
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
    for (tag, axes) in [
        ("c", Axes::Constant(paper_lines())),
        ("r", Axes::Runtime),
        ("opw", Axes::Opw(kuka_opw())),
        ("opwr", Axes::OpwRuntime),
    ] {
        let src = hmd_codegen::rust_source(&spec(2, axes)).unwrap();
        let rs = dir.join(format!("k{tag}.rs"));
        let obj = dir.join(format!("k{tag}.o"));
        std::fs::write(&rs, src).unwrap();
        let (deps, runtime) = runtime_rlib();
        let out = Command::new("rustc")
            .args([
                "--edition",
                "2021",
                "--crate-type=lib",
                "-C",
                "opt-level=2",
                "--emit=obj",
                "-o",
            ])
            .arg(&obj)
            .arg("-L")
            .arg(format!("dependency={}", deps.display()))
            .arg("--extern")
            .arg(format!("hmd_runtime={}", runtime.display()))
            .arg(&rs)
            .output()
            .expect("rustc runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let out = Command::new("objdump")
            .arg("-dr")
            .arg(&obj)
            .output()
            .expect("objdump runs");
        let whole = String::from_utf8(out.stdout).unwrap();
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
