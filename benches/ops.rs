//! Single HMD operations across orders 0..=8: how their cost grows with the order
//! (product and sin_cos, sqrt, atan2 are Theta(K^2) recurrences).

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use hmd_runtime::Hmd;
use std::time::Duration;

/// A generic HMD number of `K` coefficients with real part `x0` (all coefficients nonzero).
fn sample<const K: usize>(x0: f64, s: f64) -> Hmd<f64, K> {
    Hmd::from_coefficients(
        core::array::from_fn(|k| if k == 0 { x0 } else { s / (k as f64 + 1.5) }),
        core::array::from_fn(|k| 0.3 * s - 0.1 * k as f64),
    )
}

macro_rules! ops_orders {
    ($c:ident; $($k:literal),*) => {{
        let mut g = $c.benchmark_group("hmd_op");
        $(
            let order = $k - 1;
            let a = sample::<$k>(0.8, 0.7);
            let b = sample::<$k>(1.3, -0.4);
            g.bench_with_input(BenchmarkId::new("mul", order), &(a, b), |bn, (a, b)| {
                bn.iter(|| black_box(a).mul_hmd(black_box(b)))
            });
            g.bench_with_input(BenchmarkId::new("sin_cos", order), &a, |bn, a| {
                bn.iter(|| black_box(a).sin_cos())
            });
            g.bench_with_input(BenchmarkId::new("atan2", order), &(a, b), |bn, (a, b)| {
                bn.iter(|| black_box(a).atan2(black_box(b)))
            });
            g.bench_with_input(BenchmarkId::new("sqrt", order), &b, |bn, b| {
                bn.iter(|| black_box(b).sqrt())
            });
        )*
        g.finish();
    }};
}

fn ops(c: &mut Criterion) {
    ops_orders!(c; 1, 2, 3, 4, 5, 6, 7, 8, 9);
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_millis(500))
}

criterion_group! {
    name = benches;
    config = config();
    targets = ops
}
criterion_main!(benches);
