//! Measures what `#[chain3c(order = 3, ...)]` spends at expansion time: tracing the
//! runtime's IK and FK with codegen's symbolic scalar, optimizing and emitting tokens
//! (`hmd_codegen::rust_kernels`, the call the macro makes). Run in the profile the proc macro
//! is built with (`cargo run --example expansion_time -p hmd-macros`, the dev profile by
//! default) and with `--release` for comparison. Prints numbers; asserts nothing.

use hmd_codegen::{Axes, KernelSpec};
use hmd_runtime::Line;
use std::time::Instant;

fn main() {
    let s = core::f64::consts::FRAC_1_SQRT_2;
    let lines = [
        Line::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]).expect("line"),
        Line::new([s, 0.0, s], [0.5 * s, 0.0, -0.5 * s]).expect("line"),
        Line::through_point([-s, -s, 0.0], [0.0, 0.0, 2.0f64.sqrt()]).expect("line"),
    ];
    let profile = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    for (what, axes) in [
        ("constant axes", Axes::Constant(lines)),
        ("runtime axes", Axes::Runtime),
    ] {
        for order in [3usize, 6, 10] {
            let spec = KernelSpec {
                name: "PaperArm".into(),
                order,
                axes,
                scalar: hmd_codegen::ScalarType::F64,
            };
            let runs = if order == 3 { 5 } else { 1 };
            let mut best = f64::INFINITY;
            let mut len = 0;
            for _ in 0..runs {
                let t0 = Instant::now();
                let tokens = hmd_codegen::rust_kernels(&spec).expect("kernels generate");
                best = best.min(t0.elapsed().as_secs_f64());
                len = tokens.to_string().len();
            }
            println!(
                "{profile}: order {order:2}, {what}: rust_kernels {:8.1} ms (best of {runs}), {} KiB of tokens",
                best * 1e3,
                len / 1024
            );
        }
    }
}
