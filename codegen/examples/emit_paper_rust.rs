//! Writes the paper arm's Rust kernels for an order (default 3) to stdout:
//! `cargo run -p hmd-codegen --example emit_paper_rust -- 3 [runtime]`.

use hmd_codegen::{rust_source, Axes, KernelSpec};
use hmd_runtime::Line;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let order: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(3);
    let p = hmd_test_kit::paper::example();
    let line = |i: usize| Line::new(p.directions[i], p.moments[i]);
    let lines = [line(0)?, line(1)?, line(2)?];
    let axes = if args.get(2).map(String::as_str) == Some("runtime") {
        Axes::Runtime
    } else {
        Axes::Constant(lines)
    };
    let spec = KernelSpec {
        name: "paper_arm".into(),
        order,
        axes,
        scalar: hmd_codegen::ScalarType::F64,
    };
    print!("{}", rust_source(&spec)?);
    Ok(())
}
