//! One complete inverse (both branches, status words, all coefficients) and one forward
//! kinematics, for two chains at orders 0, 1, 2, 3, 4, 6, 8, by every implementation:
//!
//! - `unrolled`: the `chain3c` macro's kernel with the chain's axes fixed (`ik_flat`);
//! - `unrolled_rt`: the macro's runtime-axes kernel (calibrated robot), axes passed in;
//! - `generic`: the runtime's `Chain3C::<f64>::inverse_kernel::<K>`;
//! - `c`: codegen's C header for the chain's constant axes, compiled at `-O2` (cc crate's
//!   compiler) into a shared library at startup, called through FFI;
//! - `num_dual`: Algorithm 1 written with num-dual types (benches/common/num_dual_ik.rs);
//! - `fd_unrolled`, `fd_generic`: finite differences, `2m + 1` order-0 inverses (unrolled
//!   or generic kernel) and central differences (orders 1 and 2: m = 1; order 3: m = 2).
//!
//! All implementations of one chain and order run back to back, so the ratios the report
//! prints come from measurements close in time (the machine is shared).
//!
//! Benchmark ids: `ik_<chain>/<implementation>/<order>`, `fk_<chain>/<implementation>/<order>`.
//! Run `scripts/bench_report` afterwards for the markdown tables.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use hmd_runtime::DualTensor;
use std::time::Duration;

mod common;
use common::c_ffi::CKernel;
use common::fd;
use common::fixtures::{self, ChainId};
use common::num_dual_ik as nd;
// The macro kernels (bench-kernels/).
use hmd_bench_kernels as unrolled;

/// The benchmarked orders.
const ORDERS: [usize; 7] = [0, 1, 2, 3, 4, 6, 8];

/// The step of the timed finite differences (tests/fd_accuracy.rs sweeps it).
const FD_STEP: f64 = 1e-2;

/// The 18 line coordinates of a chain for the runtime-axes kernels.
fn axes18(id: ChainId) -> [f64; 18] {
    let mut a = [0.0; 18];
    for (i, l) in fixtures::chain(id).lines().iter().enumerate() {
        a[6 * i..6 * i + 3].copy_from_slice(&l.direction());
        a[6 * i + 3..6 * i + 6].copy_from_slice(&l.moment());
    }
    a
}

/// Flat joints (3 x 2K) of the fixed joint hyper-states.
fn joints_flat<const K: usize>(id: ChainId) -> Vec<f64> {
    fixtures::joints::<K>(id)
        .iter()
        .flat_map(|h| h.re.c.into_iter().chain(h.du.c))
        .collect()
}

/// Generates and compiles the C kernels of both chains at every order.
fn c_kernels() -> Vec<CKernel> {
    let which: Vec<(ChainId, usize)> = ChainId::ALL
        .iter()
        .flat_map(|&id| ORDERS.map(|o| (id, o)))
        .collect();
    let dir = common::c_ffi::dir("hmd_c_kernels");
    let t0 = std::time::Instant::now();
    let kernels = common::c_ffi::build(&dir, &which);
    let cmd = common::c_ffi::compiler();
    let args: Vec<_> = cmd.get_args().map(|a| a.to_string_lossy()).collect();
    eprintln!(
        "C kernels ready in {:.1} s (compiled as `{} {} -shared -o lib.so src.c`, under {})",
        t0.elapsed().as_secs_f64(),
        cmd.get_program().to_string_lossy(),
        args.join(" "),
        dir.display()
    );
    kernels
}

/// Every inverse and forward kernel of chain `$id` (macro module `$m`) at the orders given
/// as `struct => K, num-dual type`.
macro_rules! chain_benches {
    ($c:ident, $ck:ident, $id:expr, $m:ident; $($o:ident => $k:literal, $t:ty);*) => {{
        let id: ChainId = $id;
        let chain = fixtures::chain(id);
        let a18 = axes18(id);
        let ck = |order: usize| *$ck.iter().find(|k| k.chain == id && k.order == order).unwrap();
        let mut g = $c.benchmark_group(format!("ik_{}", id.name()));
        $(
            let order = $k - 1;
            let target = fixtures::target::<$k>(id);
            let t: [f64; 18 * $k] = fixtures::flat(&target).try_into().unwrap();
            let mut joints = [0.0; 12 * $k];
            let mut status = [0u32; 2];
            g.bench_function(BenchmarkId::new("unrolled", order), |b| {
                b.iter(|| {
                    unrolled::$m::$o::ik_flat(
                        black_box(&t),
                        black_box(&mut joints),
                        black_box(&mut status),
                    )
                })
            });
            g.bench_function(BenchmarkId::new("unrolled_rt", order), |b| {
                b.iter(|| {
                    unrolled::runtime_axes::$o::ik_flat(
                        black_box(&a18),
                        black_box(&t),
                        black_box(&mut joints),
                        black_box(&mut status),
                    )
                })
            });
            g.bench_function(BenchmarkId::new("generic", order), |b| {
                b.iter(|| black_box(&chain).inverse_kernel::<$k>(black_box(&target)))
            });
            let k = ck(order);
            g.bench_function(BenchmarkId::new("c", order), |b| {
                b.iter(|| {
                    // SAFETY: lengths 18K / 12K / 2, as the generated header declares.
                    unsafe {
                        (k.ik)(
                            black_box(t.as_ptr()),
                            black_box(joints.as_mut_ptr()),
                            black_box(status.as_mut_ptr()),
                        )
                    }
                })
            });
            let lines = fixtures::axes(id).map(|(u, m)| nd::line::<$t>(u, m));
            let ndt = nd::target::<$t, $k>(&target);
            g.bench_function(BenchmarkId::new("num_dual", order), |b| {
                b.iter(|| nd::inverse::<$t>(black_box(&lines), black_box(&ndt)))
            });
            if (1..=3).contains(&order) {
                finite_differences(&mut g, id, order);
            }
        )*
        g.finish();

        let mut g = $c.benchmark_group(format!("fk_{}", id.name()));
        $(
            let order = $k - 1;
            let jt = fixtures::joints::<$k>(id);
            let j: [f64; 6 * $k] = joints_flat::<$k>(id).try_into().unwrap();
            let mut target = [0.0; 18 * $k];
            g.bench_function(BenchmarkId::new("unrolled", order), |b| {
                b.iter(|| unrolled::$m::$o::fk_flat(black_box(&j), black_box(&mut target)))
            });
            g.bench_function(BenchmarkId::new("unrolled_rt", order), |b| {
                b.iter(|| {
                    unrolled::runtime_axes::$o::fk_flat(
                        black_box(&a18),
                        black_box(&j),
                        black_box(&mut target),
                    )
                })
            });
            g.bench_function(BenchmarkId::new("generic", order), |b| {
                b.iter(|| black_box(&chain).forward_tensor::<$k>(black_box(&jt)))
            });
            let k = ck(order);
            g.bench_function(BenchmarkId::new("c", order), |b| {
                b.iter(|| {
                    // SAFETY: lengths 6K / 18K, as the generated header declares.
                    unsafe { (k.fk)(black_box(j.as_ptr()), black_box(target.as_mut_ptr())) }
                })
            });
        )*
        g.finish();
    }};
}

/// Finite differences for derivatives up to `order` (1, 2: m = 1; 3: m = 2), with the
/// unrolled and with the generic order-0 kernel.
fn finite_differences(
    g: &mut criterion::BenchmarkGroup<criterion::measurement::WallTime>,
    id: ChainId,
    order: usize,
) {
    let chain = fixtures::chain(id);
    let ik0: fn(&[f64; 18], &mut [f64; 12], &mut [u32; 2]) = match id {
        ChainId::Paper => unrolled::paper::O0::ik_flat,
        ChainId::Generic => unrolled::generic_lines::O0::ik_flat,
    };
    let run0 = |t: &[f64; 18]| {
        let mut j = [0.0; 12];
        let mut st = [0u32; 2];
        ik0(black_box(t), &mut j, &mut st);
        fd::sample_of_flat(&j)
    };
    if order < 3 {
        let s: [DualTensor<f64, 1>; 3] = fd::samples(id, 0.0, FD_STEP, 1).try_into().unwrap();
        let f: [[f64; 18]; 3] = s.map(|t| fixtures::flat(&t).try_into().unwrap());
        g.bench_function(BenchmarkId::new("fd_unrolled", order), |b| {
            b.iter(|| {
                let x: [fd::Sample; 3] = core::array::from_fn(|i| run0(&f[i]));
                fd::central3(&x, black_box(FD_STEP))
            })
        });
        g.bench_function(BenchmarkId::new("fd_generic", order), |b| {
            b.iter(|| {
                let ch = black_box(&chain);
                let x: [fd::Sample; 3] = core::array::from_fn(|i| {
                    fd::sample_of(&ch.inverse_kernel::<1>(black_box(&s[i])).0)
                });
                fd::central3(&x, black_box(FD_STEP))
            })
        });
    } else {
        let s: [DualTensor<f64, 1>; 5] = fd::samples(id, 0.0, FD_STEP, 2).try_into().unwrap();
        let f: [[f64; 18]; 5] = s.map(|t| fixtures::flat(&t).try_into().unwrap());
        g.bench_function(BenchmarkId::new("fd_unrolled", order), |b| {
            b.iter(|| {
                let x: [fd::Sample; 5] = core::array::from_fn(|i| run0(&f[i]));
                fd::central5(&x, black_box(FD_STEP))
            })
        });
        g.bench_function(BenchmarkId::new("fd_generic", order), |b| {
            b.iter(|| {
                let ch = black_box(&chain);
                let x: [fd::Sample; 5] = core::array::from_fn(|i| {
                    fd::sample_of(&ch.inverse_kernel::<1>(black_box(&s[i])).0)
                });
                fd::central5(&x, black_box(FD_STEP))
            })
        });
    }
}

fn kernels(c: &mut Criterion) {
    use num_dual::{Dual2, Dual2_64, Dual3, Dual3_64, Dual64};
    let ck = c_kernels();
    chain_benches!(c, ck, ChainId::Paper, paper;
        O0 => 1, f64; O1 => 2, Dual64; O2 => 3, Dual2_64; O3 => 4, Dual3_64;
        O4 => 5, Dual2<Dual2_64>; O6 => 7, Dual3<Dual3_64>; O8 => 9, Dual3<Dual3<Dual2_64>>);
    chain_benches!(c, ck, ChainId::Generic, generic_lines;
        O0 => 1, f64; O1 => 2, Dual64; O2 => 3, Dual2_64; O3 => 4, Dual3_64;
        O4 => 5, Dual2<Dual2_64>; O6 => 7, Dual3<Dual3_64>; O8 => 9, Dual3<Dual3<Dual2_64>>);
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_millis(1500))
}

criterion_group! {
    name = benches;
    config = config();
    targets = kernels
}
criterion_main!(benches);
