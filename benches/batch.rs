//! Batch against single call, per target, at n = 1024 targets along the fixtures' joint
//! path, for two chains at orders 0, 1, 2, 3, 4, 6, 8:
//!
//! - `rust_single`: the `chain3c` macro's `ik_flat` called n times;
//! - `rust_many`: its `ik_many` on the n targets (8 lanes on AVX-512, 4 on AVX2 + FMA);
//! - `rust_many_w8`, `rust_many_w4`, `rust_many_loop`: the same with the dispatch capped by
//!   `hmd_runtime::limit_x86_level` at 4 (8 lanes), 3 (4 lanes) and 0 (the loop over the
//!   baseline single call), each level this CPU runs;
//! - `c_single`, `c_many`: codegen's C `P_ik` n times and `P_ik_many` once (the header
//!   compiled at `-O2` by the cc crate's compiler, default flags: the single call's
//!   `P_DISPATCH` picks the AVX2+FMA copy if the CPU has it, the batch its lane width);
//! - `c_many_w8`, `c_many_w4`, `c_many_w2`: the batch with its lane width forced (8 lanes
//!   in AVX-512, 4 in AVX2 + FMA, 2 in SSE2), each width this CPU runs;
//! - `paired`: `rust_single`, `rust_many`, `c_single` and `c_many` in turn inside every
//!   sample (its reported time is their sum); after each chain a table on stderr gives,
//!   per order, each one's median ns per target and the median and quartiles of the
//!   per-sample ratios single / batch, the ratios to read on a shared, noisy machine;
//! - at n = 65536, order 3: `rust_many` against `rust_many_par` (all available threads);
//! - `single_isa`, paper arm: the C single call `P_ik` n times, its one copy forced to the
//!   baseline (`base`), x86-64-v3 (`v3`, AVX2 + FMA) and x86-64-v4 (`v4`, AVX-512) by
//!   `P_DISPATCH` (`P_NO_LANES`: the batch code is not built), each level this CPU runs:
//!   which copy `target_clones` should offer; `single_isa/paired/<order>` times the
//!   copies in turn inside every sample and prints, per order, each one's per-sample time
//!   over the v3 copy's (median and quartiles).
//!
//! Ids: `batch_<chain>/<variant>/<order>` (throughput in targets), `batch_par/<variant>/3`,
//! `single_isa/<level>/<order>`, `single_isa/paired/<order>`.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::time::{Duration, Instant};

mod common;
use common::c_ffi::CKernel;
use common::fixtures::{self, ChainId};
// The macro kernels (bench-kernels/); the runtime-axes ones are not timed here.
use hmd_bench_kernels as unrolled;

/// The benchmarked orders.
const ORDERS: [usize; 7] = [0, 1, 2, 3, 4, 6, 8];
/// Targets per batch.
const N: usize = 1024;
/// Targets of the parallel comparison.
const N_PAR: usize = 65536;

/// `n` flat targets (9 x 2K) along the fixtures' joint path.
fn targets<const K: usize>(id: ChainId, n: usize) -> Vec<Vec<f64>> {
    let chain = fixtures::chain(id);
    (0..n)
        .map(|i| {
            fixtures::flat(&chain.forward_tensor(&fixtures::joints_at::<K>(id, i as f64 * 1e-3)))
        })
        .collect()
}

/// The targets as arrays of the kernels' length `L = 18 K`.
fn arrays<const L: usize>(t: Vec<Vec<f64>>) -> Vec<[f64; L]> {
    t.into_iter()
        .map(|t| t.try_into().expect("9 x 2K values"))
        .collect()
}

fn c_kernels() -> Vec<CKernel> {
    let which: Vec<(ChainId, usize)> = ChainId::ALL
        .iter()
        .flat_map(|&id| ORDERS.map(|o| (id, o)))
        .collect();
    let dir = common::c_ffi::dir("hmd_c_kernels");
    common::c_ffi::build(&dir, &which)
}

macro_rules! chain_batch {
    ($c:ident, $ck:ident, $id:expr, $m:ident; $($o:ident => $k:literal),*) => {{
        let mut g = $c.benchmark_group(format!("batch_{}", $id.name()));
        g.throughput(Throughput::Elements(N as u64));
        let mut paired: Vec<(usize, Vec<[f64; 4]>)> = Vec::new();
        $(
            {
                use unrolled::$m::$o as R;
                let order = $k - 1;
                let ts: Vec<[f64; 18 * $k]> = arrays(targets::<$k>($id, N));
                let mut joints = vec![[0.0f64; 12 * $k]; N];
                let mut status = vec![[0u32; 2]; N];
                g.bench_with_input(BenchmarkId::new("rust_single", order), &ts, |b, ts| {
                    b.iter(|| {
                        for ((t, j), s) in ts.iter().zip(&mut joints).zip(&mut status) {
                            R::ik_flat(black_box(t), j, s);
                        }
                    })
                });
                g.bench_with_input(BenchmarkId::new("rust_many", order), &ts, |b, ts| {
                    b.iter(|| R::ik_many(black_box(ts), &mut joints, &mut status).unwrap())
                });
                // Each level the CPU runs, forced by capping the dispatch's level: 8 lanes
                // (AVX-512), 4 lanes (AVX2 + FMA), the loop over the baseline single call.
                let cpu = hmd_runtime::x86_level();
                for (variant, level) in [("rust_many_w8", 4u8), ("rust_many_w4", 3), ("rust_many_loop", 0)] {
                    if cpu >= level {
                        hmd_runtime::limit_x86_level(level);
                        g.bench_with_input(BenchmarkId::new(variant, order), &ts, |b, ts| {
                            b.iter(|| R::ik_many(black_box(ts), &mut joints, &mut status).unwrap())
                        });
                    }
                }
                hmd_runtime::limit_x86_level(u8::MAX);
                let k = $ck
                    .iter()
                    .find(|k| k.chain == $id && k.order == order)
                    .expect("C kernel built");
                let flat: Vec<f64> = ts.iter().flatten().copied().collect();
                let mut jf = vec![0.0f64; N * 12 * $k];
                let mut sf = vec![0u32; N * 2];
                g.bench_with_input(BenchmarkId::new("c_single", order), &ts, |b, ts| {
                    b.iter(|| {
                        for (i, t) in ts.iter().enumerate() {
                            let (j, s) = (&mut jf[i * 12 * $k..(i + 1) * 12 * $k], &mut sf[2 * i..2 * i + 2]);
                            k.ik(black_box(t), j, s.try_into().unwrap());
                        }
                    })
                });
                g.bench_with_input(BenchmarkId::new("c_many", order), &flat, |b, flat| {
                    b.iter(|| k.ik_many(black_box(flat), &mut jf, &mut sf))
                });
                // Each lane width the CPU runs, forced.
                for (width, ok) in hmd_test_kit::c_lane_widths() {
                    if ok {
                        k.set_lanes_width(width as i32);
                        g.bench_with_input(BenchmarkId::new(format!("c_many_w{width}"), order), &flat, |b, flat| {
                            b.iter(|| k.ik_many(black_box(flat), &mut jf, &mut sf))
                        });
                    }
                }
                k.set_lanes_width(0);
                // The four in turn inside every sample (the same iteration count each), so
                // that a slow period of the shared machine falls on all alike: the per-sample
                // ratios single / batch are the ones to read on a noisy guest.
                let mut samples: Vec<[f64; 4]> = Vec::new();
                g.bench_function(BenchmarkId::new("paired", order), |b| {
                    b.iter_custom(|iters| {
                        let time = |f: &mut dyn FnMut()| {
                            let t0 = Instant::now();
                            for _ in 0..iters {
                                f();
                            }
                            t0.elapsed()
                        };
                        let ts = black_box(&ts);
                        let d = [
                            time(&mut || {
                                for ((t, j), s) in ts.iter().zip(&mut joints).zip(&mut status) {
                                    R::ik_flat(t, j, s);
                                }
                            }),
                            time(&mut || R::ik_many(ts, &mut joints, &mut status).unwrap()),
                            time(&mut || {
                                for (i, t) in ts.iter().enumerate() {
                                    let (j, s) = (&mut jf[i * 12 * $k..(i + 1) * 12 * $k], &mut sf[2 * i..2 * i + 2]);
                                    k.ik(t, j, s.try_into().unwrap());
                                }
                            }),
                            time(&mut || k.ik_many(black_box(&flat), &mut jf, &mut sf)),
                        ];
                        let total: Duration = d.iter().sum();
                        // Samples long enough for the clock (warm-up ones start at 1 iteration).
                        if total.as_micros() >= 2000 {
                            samples.push(d.map(|x| x.as_secs_f64() * 1e9 / (iters as f64 * N as f64)));
                        }
                        total
                    })
                });
                paired.push((order, samples));
            }
        )*
        g.finish();
        // Only the orders the filter ran.
        paired.retain(|(_, s)| !s.is_empty());
        if !paired.is_empty() {
        eprintln!(
            "batch_{}/paired: ns per target (median over samples) and per-sample single / batch ratio: median [lower quartile, upper quartile]",
            $id.name()
        );
        eprintln!("| order | Rust single | Rust ik_many | C single | C batch | Rust single / batch | C single / batch | samples |");
        eprintln!("|---|---|---|---|---|---|---|---|");
        for (order, s) in paired.drain(..) {
            let med = |i: usize| common::quartiles(s.iter().map(|x| x[i]).collect())[1];
            let r = common::quartiles(s.iter().map(|x| x[0] / x[1]).collect());
            let c = common::quartiles(s.iter().map(|x| x[2] / x[3]).collect());
            eprintln!(
                "| {order} | {:.0} ns | {:.0} ns | {:.0} ns | {:.0} ns | {:.2}x [{:.2}, {:.2}] | {:.2}x [{:.2}, {:.2}] | {} |",
                med(0), med(1), med(2), med(3), r[1], r[0], r[2], c[1], c[0], c[2], s.len()
            );
        }
        }
    }};
}

/// The C single call compiled once per x86-64 level (baseline, v3, v4) that this CPU runs.
fn single_isa(c: &mut Criterion) {
    let levels = hmd_test_kit::c_lane_widths();
    let variants = [
        ("base", "#define {UP}_NO_DISPATCH", true),
        (
            "v3",
            "#define {UP}_DISPATCH __attribute__((target(\"arch=x86-64-v3\")))",
            levels[1].1,
        ),
        (
            "v4",
            "#define {UP}_DISPATCH __attribute__((target(\"arch=x86-64-v4\")))",
            levels[0].1,
        ),
    ];
    let which: Vec<(ChainId, usize)> = ORDERS.map(|o| (ChainId::Paper, o)).to_vec();
    let mut g = c.benchmark_group("single_isa");
    g.throughput(Throughput::Elements(N as u64));
    let mut built: Vec<(&str, Vec<CKernel>)> = Vec::new();
    for (name, define, runs) in variants {
        if !runs || !cfg!(target_arch = "x86_64") {
            continue;
        }
        let dir = common::c_ffi::dir("hmd_c_single_isa");
        let ks =
            common::c_ffi::build_with(&dir, &which, &format!("{define}\n#define {{UP}}_NO_LANES"));
        for k in &ks {
            let kk = k.order + 1;
            let ts = targets_dyn(ChainId::Paper, k.order, N);
            let mut jf = vec![0.0f64; 12 * kk];
            let mut sf = [0u32; 2];
            g.bench_with_input(BenchmarkId::new(name, k.order), &ts, |b, ts| {
                b.iter(|| {
                    for t in ts {
                        k.ik(black_box(t), &mut jf, &mut sf);
                    }
                })
            });
        }
        built.push((name, ks));
    }
    // Every level in turn inside each sample (the ids above are seconds apart, and this
    // project's guests move by 20 % in that time): the per-sample ratio of each level's
    // time to the v3 copy's.
    let mut table = Vec::new();
    for order in ORDERS {
        if built.len() < 2 {
            break;
        }
        let ks: Vec<CKernel> = built
            .iter()
            .map(|(_, ks)| *ks.iter().find(|k| k.order == order).expect("built"))
            .collect();
        let ts = targets_dyn(ChainId::Paper, order, N);
        let mut jf = vec![0.0f64; 12 * (order + 1)];
        let mut sf = [0u32; 2];
        let mut samples: Vec<Vec<f64>> = Vec::new();
        g.bench_function(BenchmarkId::new("paired", order), |b| {
            b.iter_custom(|iters| {
                let d: Vec<Duration> = ks
                    .iter()
                    .map(|k| {
                        let t0 = Instant::now();
                        for _ in 0..iters {
                            for t in &ts {
                                k.ik(black_box(t), &mut jf, &mut sf);
                            }
                        }
                        t0.elapsed()
                    })
                    .collect();
                let total: Duration = d.iter().sum();
                if total.as_micros() >= 2000 {
                    samples.push(d.iter().map(Duration::as_secs_f64).collect());
                }
                total
            })
        });
        if !samples.is_empty() {
            table.push((order, samples));
        }
    }
    g.finish();
    if !table.is_empty() {
        eprintln!("single_isa/paired: per-sample time of each copy over the v3 copy's, median [lower quartile, upper quartile]");
        let names: Vec<&str> = built.iter().map(|(n, _)| *n).collect();
        let others: Vec<usize> = (0..names.len()).filter(|&v| v != 1).collect();
        let heads: Vec<String> = others
            .iter()
            .map(|&v| format!("{} / v3", names[v]))
            .collect();
        eprintln!("| order | {} | samples |", heads.join(" | "));
        eprintln!("|---|{}---|", "---|".repeat(others.len()));
        for (order, samples) in table {
            let cells: Vec<String> = others
                .iter()
                .map(|&v| {
                    let q = common::quartiles(samples.iter().map(|s| s[v] / s[1]).collect());
                    format!("{:.3} [{:.3}, {:.3}]", q[1], q[0], q[2])
                })
                .collect();
            eprintln!("| {order} | {} | {} |", cells.join(" | "), samples.len());
        }
    }
}

/// `targets` for a run-time order (the fixtures are generic over K).
fn targets_dyn(id: ChainId, order: usize, n: usize) -> Vec<Vec<f64>> {
    match order {
        0 => targets::<1>(id, n),
        1 => targets::<2>(id, n),
        2 => targets::<3>(id, n),
        3 => targets::<4>(id, n),
        4 => targets::<5>(id, n),
        6 => targets::<7>(id, n),
        8 => targets::<9>(id, n),
        _ => unreachable!("ORDERS"),
    }
}

fn batch(c: &mut Criterion) {
    let ck = c_kernels();
    chain_batch!(c, ck, ChainId::Paper, paper;
        O0 => 1, O1 => 2, O2 => 3, O3 => 4, O4 => 5, O6 => 7, O8 => 9);
    chain_batch!(c, ck, ChainId::Generic, generic_lines;
        O0 => 1, O1 => 2, O2 => 3, O3 => 4, O4 => 5, O6 => 7, O8 => 9);

    use unrolled::paper::O3 as R;
    let ts: Vec<[f64; 72]> = arrays(targets::<4>(ChainId::Paper, N_PAR));
    let mut joints = vec![[0.0f64; 48]; N_PAR];
    let mut status = vec![[0u32; 2]; N_PAR];
    let mut g = c.benchmark_group("batch_par");
    g.throughput(Throughput::Elements(N_PAR as u64));
    g.bench_function(BenchmarkId::new("rust_many", 3), |b| {
        b.iter(|| R::ik_many(black_box(&ts), &mut joints, &mut status).unwrap())
    });
    g.bench_function(BenchmarkId::new("rust_many_par", 3), |b| {
        b.iter(|| R::ik_many_par(0, black_box(&ts), &mut joints, &mut status).unwrap())
    });
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_millis(1500))
}

criterion_group! {
    name = benches;
    config = config();
    targets = single_isa, batch
}
criterion_main!(benches);
