//! Operation counts of the `ik`, `ik_error` (the conditioning estimate) and `ik_tracked`
//! (the running error bound) kernels, constant axes or parameters, for the paper arm and
//! the KUKA KR6 R700 sixx: `cargo run --release -p hmd-codegen --example ik_error_counts`.

use hmd_codegen::abi::KernelKind;
use hmd_codegen::{kernel, Axes, KernelSpec, ScalarType};
use hmd_runtime::{Chain3C, Line, OpwArm};

fn main() {
    let p = hmd_test_kit::paper::example();
    let chain = Chain3C::new(core::array::from_fn(|i| {
        Line::new(p.directions[i], p.moments[i]).expect("line")
    }))
    .expect("chain");
    // examples/kuka_kr6_r700_sixx.toml, in metres (checked by the kernels' spec).
    let kr6 = OpwArm::from_flat_unchecked(&hmd_test_kit::opw_params::KR6);
    for (name, axes) in [
        ("paper arm (3C)", Axes::Constant(*chain.lines())),
        ("KUKA KR6 R700 sixx (OPW)", Axes::Opw(kr6)),
    ] {
        println!("\n{name}\n");
        println!("| order | ik ops | ik_error ops | ik_tracked ops | ik_tracked / ik |");
        println!("|---|---|---|---|---|");
        for order in [0usize, 1, 2, 3, 4, 6, 8, 10] {
            let spec = KernelSpec {
                name: "robot".into(),
                order,
                axes,
                scalar: ScalarType::F64,
            };
            let ops = |kind| kernel(kind, &spec).expect("kernel").counts_after().total();
            let (ik, err, tracked) = (
                ops(KernelKind::Ik),
                ops(KernelKind::IkError),
                ops(KernelKind::IkTracked),
            );
            println!(
                "| {order} | {ik} | {err} | {tracked} | {:.2} |",
                tracked as f64 / ik as f64
            );
        }
    }
}
