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

/// 1000 dependent register-register integer additions (1 cycle latency each on x86-64
/// cores; register operands, because some cores fold chains of immediate adds): the time per
/// addition is the core's cycle time, so `scripts/bench_report` can state the clock the
/// benchmarks actually ran at (turbo included) instead of assuming one.
#[cfg(target_arch = "x86_64")]
fn clock(c: &mut Criterion) {
    fn chain(x: u64) -> u64 {
        let mut x = x;
        for _ in 0..100 {
            // SAFETY: register-only arithmetic, no memory access, no flags relied on.
            unsafe {
                core::arch::asm!(
                    "add {0}, {1}", "add {0}, {1}", "add {0}, {1}", "add {0}, {1}",
                    "add {0}, {1}", "add {0}, {1}", "add {0}, {1}", "add {0}, {1}",
                    "add {0}, {1}", "add {0}, {1}",
                    inout(reg) x,
                    in(reg) 1u64,
                    options(pure, nomem, nostack)
                );
            }
        }
        x
    }
    c.bench_function("clock/dependent_int_adds_1000", |b| {
        b.iter(|| chain(black_box(7)))
    });
}

#[cfg(not(target_arch = "x86_64"))]
fn clock(_: &mut Criterion) {}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(700))
}

criterion_group! {
    name = benches;
    config = config();
    targets = ops, clock
}
criterion_main!(benches);
