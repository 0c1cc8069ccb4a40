//! Emits kernels with the codegen library at build time:
//! - C headers (paper arm order 3 with constant axes, order 2 with runtime axes) written to
//!   OUT_DIR by `hmd_codegen::write_c_header`, compiled with `cc` (C99, -Wall -Wextra
//!   -Wpedantic -Werror) in implementation mode (`#define P_IMPLEMENTATION`) and linked
//!   into this crate, with Rust bindings from `hmd_codegen::rust_c_bindings`;
//! - Rust kernels for orders 0..=6, constant and runtime axes, `include!`d by src/lib.rs,
//!   and for the lanes test orders 0, 1, 3 and 6 again with the lanes in debug builds too.

use hmd_codegen::{
    rust_c_bindings, rust_source, rust_source_with, write_c_header, write_if_changed, Axes,
    EmitOptions, KernelSpec,
};
use hmd_runtime::Line;
use std::path::PathBuf;

fn paper_lines() -> [Line<f64>; 3] {
    let p = hmd_test_kit::paper::example();
    core::array::from_fn(|i| Line::new(p.directions[i], p.moments[i]).expect("unit line"))
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=../examples/paper_example.json");
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let lines = paper_lines();
    let spec = |order, axes| KernelSpec {
        name: "paper_arm".into(),
        order,
        axes,
        scalar: hmd_codegen::ScalarType::F64,
    };

    write_c_header(
        &spec(3, Axes::Constant(lines)),
        "paper3",
        &out.join("paper3.h"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    write_c_header(&spec(2, Axes::Runtime), "rt2", &out.join("rt2.h"))
        .unwrap_or_else(|e| panic!("{e}"));
    // The one translation unit that defines the kernels (single-header library mode),
    // and their Rust bindings printed from the same ABI descriptions.
    let implementation = "#define PAPER3_IMPLEMENTATION\n#include \"paper3.h\"\n\
                          #define RT2_IMPLEMENTATION\n#include \"rt2.h\"\n";
    let wrapper_path = out.join("kernels.c");
    write_if_changed(&wrapper_path, implementation).unwrap_or_else(|e| panic!("{e}"));
    for (order, axes, prefix) in [
        (3, Axes::Constant(lines), "paper3"),
        (2, Axes::Runtime, "rt2"),
    ] {
        let ffi = rust_c_bindings(&spec(order, axes), prefix).unwrap_or_else(|e| panic!("{e}"));
        write_if_changed(&out.join(format!("{prefix}_ffi.rs")), &ffi)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    cc::Build::new()
        .file(&wrapper_path)
        .include(&out)
        .std("c99")
        .flag("-Wall")
        .flag("-Wextra")
        .flag("-Wpedantic")
        .flag("-Werror")
        .compile("hmd_kernels");
    println!("cargo:rustc-link-lib=m");

    for order in 0..=6 {
        for (tag, axes) in [("c", Axes::Constant(lines)), ("r", Axes::Runtime)] {
            let src = rust_source(&spec(order, axes)).unwrap_or_else(|e| panic!("{e}"));
            write_if_changed(&out.join(format!("o{order}{tag}.rs")), &src)
                .unwrap_or_else(|e| panic!("{e}"));
        }
    }
    // The lanes test's kernels: the lanes compiled and called in this debug build too (the
    // others have them in optimized builds only, the default).
    let in_debug = EmitOptions {
        lanes_in_debug: true,
        ..EmitOptions::default()
    };
    for order in [0, 1, 3, 6] {
        let src = rust_source_with(&spec(order, Axes::Constant(lines)), &in_debug)
            .unwrap_or_else(|e| panic!("{e}"));
        write_if_changed(&out.join(format!("lanes_o{order}c.rs")), &src)
            .unwrap_or_else(|e| panic!("{e}"));
    }
}
