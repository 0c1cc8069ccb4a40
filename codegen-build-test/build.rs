//! Emits kernels with the codegen library at build time:
//! - C headers (paper arm order 3 with constant axes, order 2 with runtime axes) written to
//!   OUT_DIR by `hmd_codegen::write_c_header`, compiled with `cc` (C99, -Wall -Wextra
//!   -Wpedantic -Werror) behind non-inline wrappers and linked into this crate;
//! - Rust kernels for orders 0..=6, constant and runtime axes, `include!`d by src/lib.rs.

use hmd_codegen::{rust_source, write_c_header, write_if_changed, Axes, KernelSpec};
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
    };

    write_c_header(
        &spec(3, Axes::Constant(lines)),
        "paper3",
        &out.join("paper3.h"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    write_c_header(&spec(2, Axes::Runtime), "rt2", &out.join("rt2.h"))
        .unwrap_or_else(|e| panic!("{e}"));
    let wrapper = r#"#include "paper3.h"
#include "rt2.h"
void hmd_paper3_ik(const double *target, double *joints, uint32_t *status) { paper3_ik(target, joints, status); }
void hmd_paper3_fk(const double *joints, double *target) { paper3_fk(joints, target); }
void hmd_rt2_ik(const double *axes, const double *target, double *joints, uint32_t *status) { rt2_ik(axes, target, joints, status); }
void hmd_rt2_fk(const double *axes, const double *joints, double *target) { rt2_fk(axes, joints, target); }
"#;
    let wrapper_path = out.join("wrappers.c");
    write_if_changed(&wrapper_path, wrapper).unwrap_or_else(|e| panic!("{e}"));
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
}
