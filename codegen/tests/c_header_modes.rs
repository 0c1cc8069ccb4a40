//! The single-header library modes of the C header: declarations only, implementation
//! (`P_IMPLEMENTATION`, external linkage, linked from two translation units) and
//! `P_STATIC_INLINE`, each strict C99 and C++17; a constant `P_LANES_WIDTH` leaves the
//! wider lanes out; `-ffast-math` refused; the `_AT` offset macros address the elements the
//! runtime's typed values have; hostile robot names stay inside the banner comment; the
//! definitions compile warning-free at -O3 and with any -march (the target attributes add
//! instruction sets to the command line's, they do not replace it). The headers with
//! `ik_tracked` pass the front end in every mode too.

mod common;
use common::*;
use hmd_codegen::{c_header, Axes, KernelSpec};
use hmd_runtime::{Chain3C, DualTensor, Hmd};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmd-modes-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn output(cmd: &mut Command) -> Output {
    cmd.output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"))
}

fn run(cmd: &mut Command) -> String {
    let out = output(cmd);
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

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn every_mode_compiles_as_strict_c99_and_cpp17() {
    let dir = tmp_dir("compile");
    for (tag, axes) in [
        ("c", Axes::Constant(paper_lines())),
        ("r", Axes::Runtime),
        ("opw", Axes::Opw(kuka_opw())),
        ("opwr", Axes::OpwRuntime),
    ] {
        write(&dir, "k.h", &c_header(&spec(1, axes), "k").unwrap());
        for mode in [
            "",
            "#define K_IMPLEMENTATION\n",
            "#define K_STATIC_INLINE\n",
        ] {
            // A user-defined K_FUNC is put in front of every function: where it goes is a
            // question of syntax, so those builds stop after the front end's checks
            // (-fsyntax-only: about a third of the time of compiling each body's six
            // copies, three instruction sets and three lane widths), and the plain builds compile to objects.
            for func in ["", "#define K_FUNC __attribute__((cold))\n"] {
                let src = format!("{mode}{func}#include \"k.h\"\n#include \"k.h\"\n");
                let c = write(&dir, "tu.c", &src);
                let cpp = write(&dir, "tu.cpp", &src);
                let syntax = !func.is_empty();
                let object = |cmd: &mut Command, o: &str| {
                    if syntax {
                        cmd.arg("-fsyntax-only");
                    } else {
                        cmd.arg("-c").arg("-o").arg(dir.join(o));
                    }
                };
                let mut gcc = Command::new("gcc");
                gcc.args(C99).arg(&c);
                object(&mut gcc, "c.o");
                run(&mut gcc);
                let mut gxx = Command::new("g++");
                gxx.args(CXX17).arg(&cpp);
                object(&mut gxx, "cpp.o");
                run(&mut gxx);
                if syntax {
                    continue;
                }
                let syms = run(Command::new("nm").arg(dir.join("c.o")));
                // External linkage: a plain symbol, or an ifunc with the dispatch.
                let defined = syms
                    .lines()
                    .any(|l| l.ends_with(" T k_ik") || l.ends_with(" i k_ik"));
                let batch = syms
                    .lines()
                    .any(|l| l.ends_with(" T k_ik_many") || l.ends_with(" i k_ik_many"));
                assert_eq!(defined, batch, "{tag} {mode:?}: k_ik_many beside k_ik");
                assert_eq!(
                    defined,
                    mode.contains("IMPLEMENTATION"),
                    "{tag} {mode:?}: {syms}"
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The headers with `ik_tracked` (`EmitOptions::tracked`, `hmd emit-c --tracked`) in the
/// three modes, both chains, constant and runtime axes or parameters, included twice, as
/// strict C99 and C++17: front end only (`-fsyntax-only`; the test above compiles the
/// plain headers to objects, and `c_kernels.rs` / `opw_kernels.rs` run the tracked ones).
#[test]
fn tracked_headers_compile_in_every_mode() {
    use hmd_codegen::{c_header_with, EmitOptions};
    let dir = tmp_dir("tracked");
    let options = EmitOptions {
        tracked: true,
        ..EmitOptions::default()
    };
    for axes in [
        Axes::Constant(paper_lines()),
        Axes::Runtime,
        Axes::Opw(kuka_opw()),
        Axes::OpwRuntime,
    ] {
        let header = c_header_with(&spec(1, axes), "k", &options).unwrap();
        assert!(
            header.contains("void k_ik_tracked_many("),
            "no tracked batch"
        );
        write(&dir, "k.h", &header);
        for mode in [
            "",
            "#define K_IMPLEMENTATION\n",
            "#define K_STATIC_INLINE\n",
        ] {
            let src = format!("{mode}#include \"k.h\"\n#include \"k.h\"\n");
            let c = write(&dir, "tu.c", &src);
            let cpp = write(&dir, "tu.cpp", &src);
            run(Command::new("gcc").args(C99).arg("-fsyntax-only").arg(&c));
            run(Command::new("g++")
                .args(CXX17)
                .arg("-fsyntax-only")
                .arg(&cpp));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A constant `K_LANES_WIDTH` cap leaves the wider lanes out of the build, and the batch
/// still compiles cleanly without them; a cap the preprocessor cannot evaluate (read at run
/// time, as the benchmarks set it) keeps every width.
/// Users build with their own flags: -O3 (GCC's maybe-uninitialized analysis runs there
/// only), -march=native (whatever this machine has, a superset of neither x86-64-v3 nor
/// x86-64-v4 in general: an `arch=` target attribute failed to inline intrinsics there) and
/// -march=x86-64-v4 (compiling only; this machine need not run it).
#[test]
fn definitions_compile_clean_at_o3_and_with_any_march() {
    let dir = tmp_dir("march");
    let float = |axes| KernelSpec {
        scalar: hmd_codegen::ScalarType::F32,
        ..spec(0, axes)
    };
    // Each build where it failed: -O3 with runtime axes and in single precision, the
    // -march builds with any kind of kernel (one each here, of five compiles in all).
    let (o3, native, v4) = (
        &["-O3"][..],
        &["-O3", "-march=native"][..],
        &["-O2", "-march=x86-64-v4"][..],
    );
    for (tag, spec, flags) in [
        ("r1", spec(1, Axes::Runtime), o3),
        ("f0", float(Axes::Constant(paper_lines())), o3),
        ("r0", spec(0, Axes::Runtime), native),
        ("c0", spec(0, Axes::Constant(paper_lines())), v4),
        ("opwr0", spec(0, Axes::OpwRuntime), native),
    ] {
        if !cfg!(target_arch = "x86_64") && flags.iter().any(|f| f.starts_with("-march")) {
            continue;
        }
        write(&dir, "k.h", &c_header(&spec, "k").unwrap());
        let tu = write(&dir, "k.c", "#define K_IMPLEMENTATION\n#include \"k.h\"\n");
        let out = output(
            Command::new("gcc")
                .args(C99)
                .args(flags)
                .arg("-c")
                .arg("-o")
                .arg(dir.join("k.o"))
                .arg(&tu),
        );
        assert!(
            out.status.success(),
            "{tag} {flags:?}:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn constant_lanes_width_leaves_the_wider_lanes_out() {
    let version = run(Command::new("gcc").arg("-dumpversion"));
    let major: u32 = version.trim().split('.').next().unwrap().parse().unwrap();
    if !cfg!(target_arch = "x86_64") || major < 12 {
        println!("note: the x86-64 lane widths need GCC 12 on x86-64 (gcc {version}): not checked");
        return;
    }
    let dir = tmp_dir("width");
    let h = c_header(&spec(1, Axes::Runtime), "k").unwrap();
    write(&dir, "k.h", &h);
    let tu = write(
        &dir,
        "tu.c",
        "int k_lanes_width;\n#define K_IMPLEMENTATION\n#include \"k.h\"\n",
    );
    for (cap, widths) in [
        ("0", [8, 4, 2].as_slice()),
        ("8", &[8, 4, 2]),
        ("4", &[4, 2]),
        ("2", &[2]),
        ("k_lanes_width", &[8, 4, 2]),
    ] {
        let def = format!("-DK_LANES_WIDTH={cap}");
        let text = run(Command::new("gcc").args(C99).arg(&def).arg("-E").arg(&tu));
        for w in [8, 4, 2] {
            for f in ["k_ik", "k_fk"] {
                for part in ["lanes", "shared", "block"] {
                    let name = format!("{f}_{part}{w}(");
                    assert_eq!(
                        text.contains(&name),
                        widths.contains(&w),
                        "{def}: {name} present {}",
                        text.contains(&name)
                    );
                }
            }
        }
        // What remains builds without warnings (no unused width, function or variable).
        run(Command::new("gcc")
            .args(C99)
            .arg(&def)
            .arg("-fsyntax-only")
            .arg(&tu));
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Implementation in one C unit; a C unit and a C++ unit call it through the declarations.
#[test]
fn implementation_mode_links_from_two_translation_units() {
    let dir = tmp_dir("link");
    let order = 1;
    write(
        &dir,
        "k.h",
        &c_header(&spec(order, Axes::Constant(paper_lines())), "k").unwrap(),
    );
    let lib = write(&dir, "k.c", "#define K_IMPLEMENTATION\n#include \"k.h\"\n");
    let user = write(
        &dir,
        "user.cpp",
        "#include \"k.h\"\nextern \"C\" void from_cpp(const double *j, double *t) { k_fk(j, t); }\n",
    );
    let main = write(
        &dir,
        "main.c",
        r#"#include <stdio.h>
#include "k.h"
void from_cpp(const double *j, double *t);
int main(void) {
    double joints[K_FK_JOINTS_LEN], a[K_TARGET_LEN], b[K_TARGET_LEN];
    int i;
    for (i = 0; i < K_FK_JOINTS_LEN; i++) joints[i] = 0.1 * i - 0.3;
    k_fk(joints, a);
    from_cpp(joints, b);
    for (i = 0; i < K_TARGET_LEN; i++) printf("%.17g %.17g\n", a[i], b[i]);
    return 0;
}
"#,
    );
    run(Command::new("gcc")
        .args(C99)
        .arg("-c")
        .arg(&lib)
        .arg("-o")
        .arg(dir.join("k.o")));
    run(Command::new("g++")
        .args(CXX17)
        .arg("-c")
        .arg(&user)
        .arg("-o")
        .arg(dir.join("user.o")));
    let exe = dir.join("main");
    run(Command::new("g++")
        .arg("-x")
        .arg("c")
        .args(C99)
        .arg(&main)
        .arg("-x")
        .arg("none")
        .arg(dir.join("k.o"))
        .arg(dir.join("user.o"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm"));
    let text = run(&mut Command::new(&exe));
    let k = order + 1;
    let joints: Vec<f64> = (0..6 * k).map(|i| 0.1 * i as f64 - 0.3).collect();
    let want = runtime_fk(&paper_lines(), order, &joints);
    let got: Vec<(f64, f64)> = text
        .lines()
        .map(|l| {
            let mut w = l.split(' ').map(|x| x.parse::<f64>().unwrap());
            (w.next().unwrap(), w.next().unwrap())
        })
        .collect();
    assert_eq!(got.len(), want.len());
    for ((a, b), w) in got.iter().zip(&want) {
        assert_eq!(a, b, "both units call the one definition");
        assert!(
            (a - w).abs() <= 1e-13 * (1.0 + w.abs()),
            "{a} vs runtime {w}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fast_math_is_refused() {
    let dir = tmp_dir("fastmath");
    write(
        &dir,
        "k.h",
        &c_header(&spec(0, Axes::Runtime), "k").unwrap(),
    );
    let tu = write(&dir, "k.c", "#define K_IMPLEMENTATION\n#include \"k.h\"\n");
    for (flags, named) in [
        (&["-ffast-math"][..], "-ffast-math"),
        (&["-ffinite-math-only"][..], "-ffast-math"),
        // Without -ffinite-math-only, but with the reassociation that breaks the lanes'
        // argument reduction of sin and cos.
        (
            &["-ffast-math", "-fno-finite-math-only"][..],
            "-fassociative-math",
        ),
        (&["-funsafe-math-optimizations"][..], "-fassociative-math"),
        (
            &[
                "-fassociative-math",
                "-fno-signed-zeros",
                "-fno-trapping-math",
            ][..],
            "-fassociative-math",
        ),
    ] {
        let out = output(
            Command::new("gcc")
                .args(C99)
                .args(flags)
                .arg("-fsyntax-only")
                .arg(&tu),
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{flags:?} accepted");
        assert!(
            err.contains("#error") && err.contains(named),
            "{flags:?}: {err}"
        );
    }
    // Plain flags, and -fno-finite-math-only (__FINITE_MATH_ONLY__ defined as 0), are fine.
    for flag in ["-O2", "-fno-finite-math-only"] {
        run(Command::new("gcc")
            .args(C99)
            .arg(flag)
            .arg("-fsyntax-only")
            .arg(&tu));
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The C program writes each element through the `_AT` macros; the test compares with the
/// runtime's typed values (`DualTensor::to_flat` for the target, the typed joints of
/// `inverse_raw` and the joints given to `forward_tensor`).
#[test]
fn at_macros_address_the_runtime_layout() {
    const K: usize = 3;
    let dir = tmp_dir("at");
    let lines = paper_lines();
    write(
        &dir,
        "k.h",
        &c_header(&spec(K - 1, Axes::Constant(lines)), "k").unwrap(),
    );
    let main = write(
        &dir,
        "main.c",
        r#"#include <stdio.h>
#define K_IMPLEMENTATION
#include "k.h"
int main(void) {
    double target[K_TARGET_LEN], joints[K_JOINTS_LEN], fk_joints[K_FK_JOINTS_LEN];
    uint32_t status[K_STATUS_LEN];
    int b, r, c, j, p, k;
    for (r = 0; r < 3; r++) for (c = 0; c < 3; c++) for (p = 0; p < 2; p++) for (k = 0; k < K_K; k++)
        if (scanf("%lf", &target[K_TARGET_AT(r, c, p, k)]) != 1) return 1;
    for (j = 0; j < 3; j++) for (p = 0; p < 2; p++) for (k = 0; k < K_K; k++)
        if (scanf("%lf", &fk_joints[K_FK_JOINT_AT(j, p, k)]) != 1) return 1;
    k_ik(target, joints, status);
    for (b = 0; b < 2; b++) for (j = 0; j < 3; j++) for (p = 0; p < 2; p++) for (k = 0; k < K_K; k++)
        printf("%.17g\n", joints[K_IK_JOINT_AT(b, j, p, k)]);
    k_fk(fk_joints, target);
    for (r = 0; r < 3; r++) for (c = 0; c < 3; c++) for (p = 0; p < 2; p++) for (k = 0; k < K_K; k++)
        printf("%.17g\n", target[K_TARGET_AT(r, c, p, k)]);
    return 0;
}
"#,
    );
    let exe = dir.join("main");
    run(Command::new("gcc")
        .args(C99)
        .arg(&main)
        .arg("-o")
        .arg(&exe)
        .arg("-lm"));
    let chain = Chain3C::new(lines).unwrap();
    let mut rng = Rng::new(17);
    let joint = |rng: &mut Rng| {
        Hmd::<f64, K>::from_coefficients(
            core::array::from_fn(|_| rng.uniform(-1.0, 1.0)),
            core::array::from_fn(|_| rng.uniform(-1.0, 1.0)),
        )
    };
    let fk_joints: [Hmd<f64, K>; 3] = core::array::from_fn(|_| joint(&mut rng));
    let target: DualTensor<f64, K> =
        chain.forward_tensor(&[joint(&mut rng), joint(&mut rng), joint(&mut rng)]);
    // The program reads in (row, col, part, k) order: the typed values' own order.
    let mut input = String::new();
    let mut push_hmd = |h: &Hmd<f64, K>| {
        for x in h.re.c.iter().chain(&h.du.c) {
            input.push_str(&format!("{x:?}\n"));
        }
    };
    target.0.iter().flatten().for_each(&mut push_hmd);
    fk_joints.iter().for_each(&mut push_hmd);
    let input = std::fs::File::open(write(&dir, "input.txt", &input)).unwrap();
    let text = run(Command::new(&exe).stdin(input));
    let got: Vec<f64> = text.lines().map(|l| l.parse().unwrap()).collect();
    let raw = chain.inverse_raw::<K>(&target);
    let mut want: Vec<f64> = Vec::new();
    for h in raw.joints.iter().flatten() {
        want.extend(h.re.c.iter().chain(&h.du.c));
    }
    let fk = chain.forward_tensor(&fk_joints);
    for h in fk.0.iter().flatten() {
        want.extend(h.re.c.iter().chain(&h.du.c));
    }
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-12 * (1.0 + w.abs()),
            "element {i}: {g} vs runtime {w}"
        );
    }
    // And the runtime's own flat layout of a tensor is the one K_TARGET_AT names.
    let mut flat = vec![0.0; 18 * K];
    target.to_flat(&mut flat).unwrap();
    let sig = hmd_codegen::abi::Signature::ik(K, false);
    let t = sig.param("target").unwrap();
    for r in 0..3 {
        for c in 0..3 {
            for k in 0..K {
                assert_eq!(
                    flat[t.offset(&[r, c, 0, k]).unwrap()],
                    target.0[r][c].re.c[k]
                );
                assert_eq!(
                    flat[t.offset(&[r, c, 1, k]).unwrap()],
                    target.0[r][c].du.c[k]
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn hostile_robot_names_stay_in_the_comment() {
    let dir = tmp_dir("names");
    for name in [
        "a */ int x; /* b",
        "x /* y",
        "trigraph ??/\nnext",
        "back\\",
        "ok?",
        "new\nline",
    ] {
        let s = KernelSpec {
            name: name.into(),
            order: 0,
            axes: Axes::Runtime,
            scalar: hmd_codegen::ScalarType::F64,
        };
        let h = c_header(&s, "k").unwrap();
        let banner: Vec<&str> = h.lines().take_while(|l| *l != " */").collect();
        let robot = banner.iter().find(|l| l.starts_with(" * robot: ")).unwrap();
        for bad in ["*/", "/*", "??", "\\\n"] {
            assert!(!robot.contains(bad), "{name:?}: {robot}");
        }
        let tu = write(&dir, "k.c", &format!("#define K_IMPLEMENTATION\n{h}"));
        run(Command::new("gcc")
            .args(C99)
            .arg("-trigraphs")
            .arg("-Wcomment")
            .arg("-fsyntax-only")
            .arg(&tu));
        run(Command::new("g++")
            .args(CXX17)
            .arg("-fsyntax-only")
            .arg("-x")
            .arg("c++")
            .arg(&tu));
        // The Rust source too (its banner is the same text in `//` comments).
        let src = hmd_codegen::rust_source(&s).unwrap();
        syn::parse_file(&src).unwrap_or_else(|e| panic!("{name:?}: {e}"));
    }
    std::fs::remove_dir_all(&dir).ok();
}
