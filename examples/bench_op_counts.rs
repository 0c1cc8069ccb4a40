//! Operation counts of the unrolled inverse kernels (codegen's counts of the emitted code,
//! constant axes) and the floor they imply, as a markdown table for BENCHMARKS.md:
//! `cargo run --release --example bench_op_counts [-- GHZ]` (default 2.6 GHz).
//!
//! Floor model (an assumption, stated in the table): simple FP operations (add, sub, mul,
//! neg, abs, min/max, compare, select) issue 2 per cycle; each division or square root
//! occupies the divider 4 cycles; sin, cos and atan2 are libm calls, listed but left out
//! of the floor.

use hmd_codegen::{op_counts, Axes, KernelSpec, OpKind};
use hmd_runtime::{Chain3C, Line};

fn chains() -> Vec<(&'static str, Chain3C<f64>)> {
    let p = hmd_test_kit::paper::example();
    let paper = Chain3C::new(core::array::from_fn(|i| {
        Line::new(p.directions[i], p.moments[i]).expect("line")
    }))
    .expect("chain");
    // The same lines as benches/common/fixtures.rs (ChainId::Generic).
    let dirs = [
        [0.62, -0.31, 0.72],
        [-0.27, 0.81, 0.52],
        [0.58, 0.44, -0.68],
    ];
    let points = [[0.10, -0.20, 0.30], [0.35, 0.12, 0.55], [-0.25, 0.40, 0.85]];
    let generic = Chain3C::new(core::array::from_fn(|i| {
        Line::through_point(dirs[i], points[i]).expect("line")
    }))
    .expect("chain");
    vec![("paper", paper), ("generic_lines", generic)]
}

fn main() {
    let ghz: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("clock in GHz"))
        .unwrap_or(2.6);
    println!(
        "| chain | order | emitted ops (traced) | add+sub+mul+neg+other | div | sqrt | sin | cos | atan2 | floor at {ghz} GHz |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (name, chain) in chains() {
        for order in [0usize, 1, 2, 3, 4, 6, 8] {
            let spec = KernelSpec {
                name: name.into(),
                order,
                axes: Axes::Constant(*chain.lines()),
                scalar: hmd_codegen::ScalarType::F64,
            };
            let c = op_counts(&spec).expect("kernels generate");
            let a = c.ik_after;
            let g = |k| a.get(k);
            let simple = g(OpKind::Add)
                + g(OpKind::Sub)
                + g(OpKind::Mul)
                + g(OpKind::Neg)
                + g(OpKind::Abs)
                + g(OpKind::MinMax)
                + g(OpKind::Cmp)
                + g(OpKind::Select);
            let div = g(OpKind::Div);
            let sqrt = g(OpKind::Sqrt);
            let cycles = simple as f64 / 2.0 + 4.0 * (div + sqrt) as f64;
            println!(
                "| {name} | {order} | {} ({}) | {simple} | {div} | {sqrt} | {} | {} | {} | {:.0} ns |",
                a.total(),
                c.ik_before.total(),
                g(OpKind::Sin),
                g(OpKind::Cos),
                g(OpKind::Atan2),
                cycles / ghz
            );
        }
    }
}
