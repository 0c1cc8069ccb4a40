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
    };
    print!("{}", c_header(&spec, "paper")?);
    Ok(())
}

/// The joint lines of examples/paper_example.json.
fn paper_lines() -> Result<[Line<f64>; 3], Box<dyn std::error::Error>> {
    let v: serde_json::Value =
        serde_json::from_str(include_str!("../../examples/paper_example.json"))?;
    let vec3 = |x: &serde_json::Value| -> [f64; 3] {
        core::array::from_fn(|i| x[i].as_f64().unwrap_or(f64::NAN))
    };
    let line = |i: usize| {
        let a = &v["axes"][i];
        Line::new(vec3(&a["direction"]), vec3(&a["moment"]))
    };
    Ok([line(0)?, line(1)?, line(2)?])
}
