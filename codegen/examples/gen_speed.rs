//! Measures how long generating the paper arm's C header and Rust source takes.
//! Run with `cargo run --release -p codegen --example gen_speed`.

use codegen::{c_header, rust_source, Axes, KernelSpec};
use hmd_runtime::Line;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let lines = [
        Line::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0])?,
        Line::new([s, 0.0, s], [0.5 * s, 0.0, -0.5 * s])?,
        Line::new([-s, -s, 0.0], [1.0, -1.0, 0.0])?,
    ];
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
