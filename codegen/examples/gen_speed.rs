//! Measures how long generating the paper arm's C header and Rust source takes.
//! Run with `cargo run --release -p hmd-codegen --example gen_speed`.

use hmd_codegen::{c_header, rust_source, Axes, KernelSpec};
use hmd_runtime::Line;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let lines = paper_lines()?;
    for order in [3usize, 8, 10] {
        for (label, axes) in [
            ("constant", Axes::Constant(lines)),
            ("runtime", Axes::Runtime),
        ] {
            let spec = KernelSpec {
                name: "paper_arm".into(),
                order,
                axes,
            };
            let t = Instant::now();
            let h = c_header(&spec, "paper")?;
            let tc = t.elapsed();
            let t = Instant::now();
            let r = rust_source(&spec)?;
            let tr = t.elapsed();
            println!(
                "order {order:2} {label:8} axes: C header {:8.1} ms ({} bytes), Rust source {:8.1} ms ({} bytes)",
                tc.as_secs_f64() * 1e3,
                h.len(),
                tr.as_secs_f64() * 1e3,
                r.len()
            );
        }
    }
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
