//! Writes the paper arm's C header for an order (default 3) to stdout:
//! `cargo run -p hmd-codegen --example emit_paper -- 3 [runtime]`.

use hmd_codegen::{c_header, Axes, KernelSpec};
use hmd_runtime::Line;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let order: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(3);
    let lines = paper_lines()?;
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
    print!("{}", c_header(&spec, "paper")?);
    Ok(())
}

/// The joint lines of the paper's example (hmd-test-kit).
fn paper_lines() -> Result<[Line<f64>; 3], Box<dyn std::error::Error>> {
    let p = hmd_test_kit::paper::example();
    let line = |i: usize| Line::new(p.directions[i], p.moments[i]);
    Ok([line(0)?, line(1)?, line(2)?])
}
