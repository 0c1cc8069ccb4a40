//! Writes the paper arm's C header for an order (default 3) to stdout:
//! `cargo run -p codegen --example emit_paper -- 3 [runtime]`.

use codegen::{c_header, Axes, KernelSpec};
use hmd_runtime::Line;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let order: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(3);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let lines = [
        Line::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0])?,
        Line::new([s, 0.0, s], [0.5 * s, 0.0, -0.5 * s])?,
        Line::new([-s, -s, 0.0], [1.0, -1.0, 0.0])?,
    ];
    let axes = if args.get(2).map(String::as_str) == Some("runtime") {
        Axes::Runtime
    } else {
        Axes::Constant(lines)
    };
    let spec = KernelSpec {
        name: "paper_arm".into(),
        order,
        axes,
    };
    print!("{}", c_header(&spec, "paper")?);
    Ok(())
}
