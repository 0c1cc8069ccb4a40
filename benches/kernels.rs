//! One complete inverse (both branches, status words, all coefficients) and one forward
//! kinematics, for two chains at orders 0, 1, 2, 3, 4, 6, 8, by every implementation:
//!
//! - `unrolled`: the `chain3c` macro's kernel with the chain's axes fixed (`ik_flat`);
//! - `unrolled_rt`: the macro's runtime-axes kernel (calibrated robot), axes passed in;
//! - `generic`: the runtime's `Chain3C::<f64>::inverse_kernel::<K>`;
//! - `num_dual`: Algorithm 1 written with num-dual types (benches/common/num_dual_ik.rs);
//! - `c`: codegen's C header for the chain's constant axes, compiled at `-O2` (cc crate's
//!   compiler) into a shared library at startup, called through FFI;
//! - `fd_generic`: finite differences, `2m + 1` order-0 inverses (generic kernel) and
//!   central differences (orders 1 and 2: m = 1; order 3: m = 2);
//! - `fd_unrolled`: the same with the unrolled order-0 kernel.
//!
//! Benchmark ids: `ik_<chain>/<implementation>/<order>`, `fk_<chain>/<implementation>/<order>`.
//! Run `scripts/bench_report` afterwards for the markdown table.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use hmd_runtime::DualTensor;
use std::time::Duration;

mod common;
#[path = "common/unrolled.rs"]
mod unrolled;
use common::fd;
use common::fixtures::{self, ChainId};
use common::num_dual_ik as nd;

/// Generic kernel and forward kinematics of one order.
macro_rules! generic_orders {
    ($c:ident, $id:expr; $($k:literal),*) => {{
        let id: ChainId = $id;
        let chain = fixtures::chain(id);
        let mut g = $c.benchmark_group(format!("ik_{}", id.name()));
        $(
            let t = fixtures::target::<$k>(id);
            g.bench_with_input(BenchmarkId::new("generic", $k - 1), &t, |b, t| {
                b.iter(|| black_box(&chain).inverse_kernel::<$k>(black_box(t)))
            });
        )*
        g.finish();
        let mut g = $c.benchmark_group(format!("fk_{}", id.name()));
        $(
            let j = fixtures::joints::<$k>(id);
            g.bench_with_input(BenchmarkId::new("generic", $k - 1), &j, |b, j| {
                b.iter(|| black_box(&chain).forward_tensor::<$k>(black_box(j)))
            });
        )*
        g.finish();
    }};
}

/// num-dual's version of one order with the number type `$t`.
macro_rules! num_dual_orders {
    ($c:ident, $id:expr; $($t:ty => $k:literal),*) => {{
        let id: ChainId = $id;
        let mut g = $c.benchmark_group(format!("ik_{}", id.name()));
        $(
            let lines = fixtures::axes(id).map(|(u, m)| nd::line::<$t>(u, m));
            let t = nd::target::<$t, $k>(&fixtures::target::<$k>(id));
            g.bench_with_input(BenchmarkId::new("num_dual", $k - 1), &(lines, t), |b, (l, t)| {
                b.iter(|| nd::inverse::<$t>(black_box(l), black_box(t)))
            });
        )*
        g.finish();
    }};
}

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

/// The macro's kernels of one order: constant axes (`$m::$o`) and runtime axes.
macro_rules! unrolled_orders {
    ($c:ident, $id:expr, $m:ident; $($o:ident => $k:literal),*) => {{
        let id: ChainId = $id;
        let a18 = axes18(id);
        let mut g = $c.benchmark_group(format!("ik_{}", id.name()));
        $(
            let t: [f64; 18 * $k] = fixtures::flat(&fixtures::target::<$k>(id)).try_into().unwrap();
            let mut joints = [0.0; 12 * $k];
            let mut status = [0u32; 2];
            g.bench_function(BenchmarkId::new("unrolled", $k - 1), |b| {
                b.iter(|| {
                    unrolled::$m::$o::ik_flat(black_box(&t), black_box(&mut joints), black_box(&mut status))
                })
            });
            g.bench_function(BenchmarkId::new("unrolled_rt", $k - 1), |b| {
                b.iter(|| {
                    unrolled::runtime_axes::$o::ik_flat(
                        black_box(&a18),
                        black_box(&t),
                        black_box(&mut joints),
                        black_box(&mut status),
                    )
                })
            });
        )*
        g.finish();
        let mut g = $c.benchmark_group(format!("fk_{}", id.name()));
        $(
            let j: [f64; 6 * $k] = joints_flat::<$k>(id).try_into().unwrap();
            let mut target = [0.0; 18 * $k];
            g.bench_function(BenchmarkId::new("unrolled", $k - 1), |b| {
                b.iter(|| unrolled::$m::$o::fk_flat(black_box(&j), black_box(&mut target)))
            });
            g.bench_function(BenchmarkId::new("unrolled_rt", $k - 1), |b| {
                b.iter(|| {
                    unrolled::runtime_axes::$o::fk_flat(
                        black_box(&a18),
                        black_box(&j),
                        black_box(&mut target),
                    )
                })
            });
        )*
        g.finish();
    }};
}

fn unrolled_kernels(c: &mut Criterion) {
    unrolled_orders!(c, ChainId::Paper, paper;
        O0 => 1, O1 => 2, O2 => 3, O3 => 4, O4 => 5, O6 => 7, O8 => 9);
    unrolled_orders!(c, ChainId::Generic, generic_lines;
        O0 => 1, O1 => 2, O2 => 3, O3 => 4, O4 => 5, O6 => 7, O8 => 9);
}

/// The benchmarked orders.
const ORDERS: [usize; 7] = [0, 1, 2, 3, 4, 6, 8];

fn c_kernels(c: &mut Criterion) {
    let which: Vec<(ChainId, usize)> = ChainId::ALL
        .iter()
        .flat_map(|&id| ORDERS.map(|o| (id, o)))
        .collect();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("hmd_c_kernels");
    let t0 = std::time::Instant::now();
    let kernels = common::c_ffi::build(&dir, &which);
    eprintln!(
        "C kernels ready in {:.1} s (compiled as {:?} -shared -o lib.so src.c, under {})",
        t0.elapsed().as_secs_f64(),
        common::c_ffi::compiler(),
        dir.display()
    );
    for id in ChainId::ALL {
        let mut g = c.benchmark_group(format!("ik_{}", id.name()));
        for k in kernels.iter().filter(|k| k.chain == id) {
            let kk = k.order + 1;
            let target = match k.order {
                0 => fixtures::flat(&fixtures::target::<1>(id)),
                1 => fixtures::flat(&fixtures::target::<2>(id)),
                2 => fixtures::flat(&fixtures::target::<3>(id)),
                3 => fixtures::flat(&fixtures::target::<4>(id)),
                4 => fixtures::flat(&fixtures::target::<5>(id)),
                6 => fixtures::flat(&fixtures::target::<7>(id)),
                8 => fixtures::flat(&fixtures::target::<9>(id)),
                o => unreachable!("order {o}"),
            };
            let mut joints = vec![0.0; 12 * kk];
            let mut status = [0u32; 2];
            g.bench_function(BenchmarkId::new("c", k.order), |b| {
                b.iter(|| {
                    // SAFETY: lengths 18K / 12K / 2 as the generated header declares.
                    unsafe {
                        (k.ik)(
                            black_box(target.as_ptr()),
                            black_box(joints.as_mut_ptr()),
                            black_box(status.as_mut_ptr()),
                        )
                    }
                })
            });
            black_box((&joints, &status));
        }
        g.finish();
        let mut g = c.benchmark_group(format!("fk_{}", id.name()));
        for k in kernels.iter().filter(|k| k.chain == id) {
            let kk = k.order + 1;
            let joints: Vec<f64> = (0..3)
                .flat_map(|j| {
                    let w = fixtures::waves(id)[j];
                    let (mut re, mut du) = (vec![0.0; kk], vec![0.0; kk]);
                    let mut f = 1.0;
                    for n in 0..kk {
                        if n > 0 {
                            f *= n as f64;
                        }
                        re[n] = w[0].derivative(n, 0.0) / f;
                        du[n] = w[1].derivative(n, 0.0) / f;
                    }
                    re.into_iter().chain(du)
                })
                .collect();
            let mut target = vec![0.0; 18 * kk];
            g.bench_function(BenchmarkId::new("c", k.order), |b| {
                b.iter(|| {
                    // SAFETY: lengths 6K / 18K as the generated header declares.
                    unsafe { (k.fk)(black_box(joints.as_ptr()), black_box(target.as_mut_ptr())) }
                })
            });
        }
        g.finish();
    }
}

fn generic(c: &mut Criterion) {
    for id in ChainId::ALL {
        generic_orders!(c, id; 1, 2, 3, 4, 5, 7, 9);
    }
}

fn num_dual(c: &mut Criterion) {
    use num_dual::{Dual2, Dual2_64, Dual3, Dual3_64, Dual64};
    for id in ChainId::ALL {
        num_dual_orders!(c, id;
            f64 => 1, Dual64 => 2, Dual2_64 => 3, Dual3_64 => 4,
            Dual2<Dual2_64> => 5, Dual3<Dual3_64> => 7, Dual3<Dual3<Dual2_64>> => 9);
    }
}

/// The step of the timed finite differences (the error study sweeps it).
const FD_STEP: f64 = 1e-2;

fn finite_differences(c: &mut Criterion) {
    for id in ChainId::ALL {
        let chain = fixtures::chain(id);
        let mut g = c.benchmark_group(format!("ik_{}", id.name()));
        let s3: [DualTensor<f64, 1>; 3] = fd::samples(id, 0.0, FD_STEP, 1).try_into().unwrap();
        let s5: [DualTensor<f64, 1>; 5] = fd::samples(id, 0.0, FD_STEP, 2).try_into().unwrap();
        // Orders 1 and 2 share the 3-point stencil (velocity and acceleration together).
        for order in [1usize, 2] {
            g.bench_with_input(BenchmarkId::new("fd_generic", order), &s3, |b, s| {
                b.iter(|| {
                    let ch = black_box(&chain);
                    let x: [fd::Sample; 3] = core::array::from_fn(|i| {
                        fd::sample_of(&ch.inverse_kernel::<1>(black_box(&s[i])).0)
                    });
                    fd::central3(&x, black_box(FD_STEP))
                })
            });
        }
        g.bench_with_input(BenchmarkId::new("fd_generic", 3), &s5, |b, s| {
            b.iter(|| {
                let ch = black_box(&chain);
                let x: [fd::Sample; 5] = core::array::from_fn(|i| {
                    fd::sample_of(&ch.inverse_kernel::<1>(black_box(&s[i])).0)
                });
                fd::central5(&x, black_box(FD_STEP))
            })
        });
        // The same with the unrolled order-0 kernel, the fastest order-0 inverse here.
        let ik0: fn(&[f64; 18], &mut [f64; 12], &mut [u32; 2]) = match id {
            ChainId::Paper => unrolled::paper::O0::ik_flat,
            ChainId::Generic => unrolled::generic_lines::O0::ik_flat,
        };
        let f3: [[f64; 18]; 3] = s3.map(|t| fixtures::flat(&t).try_into().unwrap());
        let f5: [[f64; 18]; 5] = s5.map(|t| fixtures::flat(&t).try_into().unwrap());
        for order in [1usize, 2] {
            g.bench_with_input(BenchmarkId::new("fd_unrolled", order), &f3, |b, s| {
                b.iter(|| {
                    let x: [fd::Sample; 3] = core::array::from_fn(|i| {
                        let mut j = [0.0; 12];
                        let mut st = [0u32; 2];
                        ik0(black_box(&s[i]), &mut j, &mut st);
                        fd::sample_of_flat(&j)
                    });
                    fd::central3(&x, black_box(FD_STEP))
                })
            });
        }
        g.bench_with_input(BenchmarkId::new("fd_unrolled", 3), &f5, |b, s| {
            b.iter(|| {
                let x: [fd::Sample; 5] = core::array::from_fn(|i| {
                    let mut j = [0.0; 12];
                    let mut st = [0u32; 2];
                    ik0(black_box(&s[i]), &mut j, &mut st);
                    fd::sample_of_flat(&j)
                });
                fd::central5(&x, black_box(FD_STEP))
            })
        });
        g.finish();
    }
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
    targets = unrolled_kernels, generic, c_kernels, num_dual, finite_differences
}
criterion_main!(benches);
