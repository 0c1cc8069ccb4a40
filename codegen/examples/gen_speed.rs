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
                scalar: hmd_codegen::ScalarType::F64,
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

/// The joint lines of the paper's example (hmd-test-kit).
fn paper_lines() -> Result<[Line<f64>; 3], Box<dyn std::error::Error>> {
    let p = hmd_test_kit::paper::example();
    let line = |i: usize| Line::new(p.directions[i], p.moments[i]);
    Ok([line(0)?, line(1)?, line(2)?])
}
