//! Operation counts of the `ik` and `ik_error` (running error bound) kernels of the paper
//! arm, constant axes: `cargo run --release -p hmd-codegen --example ik_error_counts`.

use hmd_codegen::abi::KernelKind;
use hmd_codegen::{kernel, Axes, KernelSpec, ScalarType};
use hmd_runtime::{Chain3C, Line};

fn main() {
    let p = hmd_test_kit::paper::example();
    let chain = Chain3C::new(core::array::from_fn(|i| {
        Line::new(p.directions[i], p.moments[i]).expect("line")
    }))
    .expect("chain");
    println!("| order | ik ops | ik_error ops | ratio |");
    println!("|---|---|---|---|");
    for order in [0usize, 1, 2, 3, 4, 6, 8, 10] {
        let spec = KernelSpec {
            name: "paper".into(),
            order,
            axes: Axes::Constant(*chain.lines()),
            scalar: ScalarType::F64,
        };
        let ik = kernel(KernelKind::Ik, &spec)
            .expect("ik")
            .counts_after()
            .total();
        let err = kernel(KernelKind::IkError, &spec)
            .expect("ik_error")
            .counts_after()
            .total();
        println!("| {order} | {ik} | {err} | {:.2} |", err as f64 / ik as f64);
    }
}
