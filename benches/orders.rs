//! The single call against the generic runtime kernel at every order 0 to 10 (issue 11's
//! "no order where the library beats the compiler"), paper arm, constant axes, one
//! complete inverse per call (both branches, status, every coefficient) on the fixtures'
//! valid target:
//!
//! - `unrolled`: the `chain3c` macro's `ik_flat` (its run-time dispatch picks the AVX2 +
//!   FMA copy where the CPU has it);
//! - `generic`: `Chain3C::<f64>::inverse_kernel::<K>` of hmd-runtime;
//! - `c`: codegen's C `P_ik`, compiled at `-O2` by the cc crate's compiler (default flags;
//!   `P_IFUNC`'s resolver picks the x86-64-v4 copy (256-bit vectors at most) or the
//!   x86-64-v3 one where the CPU has them).
//!
//! Ids: `orders_paper/<implementation>/<order>`. The code size of each C `P_ik` (bytes of
//! machine code of each instruction-set copy) is printed at start-up.
//!
//! `orders_paper_paired/<order>` times the three in turn inside every criterion sample
//! (the same iteration count each, generic first), so that a slow period of a shared
//! machine falls on all three alike; its reported time is their sum per iteration. After
//! the last order it prints a table: per order, the median and quartiles over the samples
//! of the per-sample ratios generic ÷ Rust and generic ÷ C. On a noisy guest these are
//! the ratios to read: the separate ids above are measured seconds apart.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use std::time::Instant;

mod common;
use common::fixtures::{self, ChainId};

/// The paper arm's kernel at one order, its lines as in `bench-kernels/src/lib.rs`.
macro_rules! paper_kernel {
    ($name:ident, $order:literal) => {
        #[hmd_macros::chain3c(
            order = $order,
            joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
            joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.3535533905932738, 0.0, -0.3535533905932738]),
            joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], moment = [0.9999999999999993, -0.9999999999999993, 0.0]),
        )]
        pub struct $name;
    };
}

paper_kernel!(O0, 0);
paper_kernel!(O1, 1);
paper_kernel!(O2, 2);
paper_kernel!(O3, 3);
paper_kernel!(O4, 4);
paper_kernel!(O5, 5);
paper_kernel!(O6, 6);
paper_kernel!(O7, 7);
paper_kernel!(O8, 8);
paper_kernel!(O9, 9);
paper_kernel!(O10, 10);

/// Bytes of machine code of each copy of function `name` in `lib` (`nm -S`): the
/// instruction-set copies behind `P_IFUNC` (`name_v4`, `name_v3`, `name_base`), or `name`
/// itself; empty where `nm` is missing.
fn code_sizes(lib: &std::path::Path, name: &str) -> Vec<(String, u64)> {
    let Ok(out) = std::process::Command::new("nm").arg("-S").arg(lib).output() else {
        return Vec::new();
    };
    let text = String::from_utf8_lossy(&out.stdout);
    let mut sizes = Vec::new();
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        let copy = |s: &str| {
            s == name
                || s.strip_prefix(name)
                    .is_some_and(|r| ["_v4", "_v3", "_base"].contains(&r))
        };
        if f.len() == 4 && f[2].eq_ignore_ascii_case("t") && copy(f[3]) {
            if let Ok(bytes) = u64::from_str_radix(f[1], 16) {
                sizes.push((f[3].to_string(), bytes));
            }
        }
    }
    sizes
}

fn orders(c: &mut Criterion) {
    let id = ChainId::Paper;
    let which: Vec<(ChainId, usize)> = (0..=10).map(|o| (id, o)).collect();
    let dir = common::c_ffi::dir("hmd_c_orders");
    let t0 = std::time::Instant::now();
    let defines = "#define {UP}_NO_LANES";
    let ck = common::c_ffi::build_with(&dir, &which, defines);
    eprintln!("C kernels ready in {:.1} s", t0.elapsed().as_secs_f64());
    for k in &ck {
        let lib = common::c_ffi::library_path(&dir, id, k.order, defines);
        let sizes = code_sizes(&lib, &format!("{}_o{}_ik", id.name(), k.order));
        let text: Vec<String> = sizes
            .iter()
            .map(|(n, b)| format!("{n} {b} bytes"))
            .collect();
        eprintln!("order {}: {}", k.order, text.join(", "));
    }
    let chain = fixtures::chain(id);
    macro_rules! calls {
        ($($o:ident => $k:literal),*) => {vec![$({
            let order = $k - 1;
            let target = fixtures::target::<$k>(id);
            let t: [f64; 18 * $k] = fixtures::flat(&target).try_into().unwrap();
            let k = ck.iter().find(|k| k.order == order).unwrap();
            let (mut joints, mut status) = ([0.0; 12 * $k], [0u32; 2]);
            let (mut jc, mut sc) = (vec![0.0; 12 * $k], [0u32; 2]);
            let chain = &chain;
            Calls {
                order,
                generic: Box::new(move || {
                    black_box(black_box(chain).inverse_kernel::<$k>(black_box(&target)));
                }),
                rust: Box::new(move || {
                    $o::ik_flat(black_box(&t), black_box(&mut joints), black_box(&mut status))
                }),
                c: Box::new(move || k.ik(black_box(&t), black_box(&mut jc), black_box(&mut sc))),
            }
        }),*]};
    }
    let mut calls = calls!(O0 => 1, O1 => 2, O2 => 3, O3 => 4, O4 => 5, O5 => 6, O6 => 7,
        O7 => 8, O8 => 9, O9 => 10, O10 => 11);

    let mut g = c.benchmark_group("orders_paper");
    for cl in &mut calls {
        g.bench_function(BenchmarkId::new("unrolled", cl.order), |b| {
            b.iter(|| (cl.rust)())
        });
        g.bench_function(BenchmarkId::new("generic", cl.order), |b| {
            b.iter(|| (cl.generic)())
        });
        g.bench_function(BenchmarkId::new("c", cl.order), |b| b.iter(|| (cl.c)()));
    }
    g.finish();

    let mut g = c.benchmark_group("orders_paper_paired");
    let mut table = Vec::new();
    for cl in &mut calls {
        let mut ratios: Vec<(f64, f64)> = Vec::new();
        g.bench_function(BenchmarkId::from_parameter(cl.order), |b| {
            b.iter_custom(|iters| {
                let time = |f: &mut Box<dyn FnMut() + '_>| {
                    let t0 = Instant::now();
                    for _ in 0..iters {
                        f();
                    }
                    t0.elapsed()
                };
                let generic = time(&mut cl.generic);
                let rust = time(&mut cl.rust);
                let c = time(&mut cl.c);
                // Samples long enough for the clock (warm-up ones start at 1 iteration).
                if (generic + rust + c).as_micros() >= 200 {
                    let g = generic.as_secs_f64();
                    ratios.push((g / rust.as_secs_f64(), g / c.as_secs_f64()));
                }
                generic + rust + c
            })
        });
        table.push((
            cl.order,
            common::quartiles(ratios.iter().map(|r| r.0).collect()),
            common::quartiles(ratios.iter().map(|r| r.1).collect()),
            ratios.len(),
        ));
    }
    g.finish();
    eprintln!(
        "paired samples, generic time / emitted time: median [lower quartile, upper quartile]"
    );
    eprintln!("| order | generic / Rust | generic / C | samples |");
    eprintln!("|---|---|---|---|");
    // Only the orders the filter ran.
    for (order, r, c, n) in table.into_iter().filter(|row| row.3 > 0) {
        eprintln!(
            "| {order} | {:.2} [{:.2}, {:.2}] | {:.2} [{:.2}, {:.2}] | {n} |",
            r[1], r[0], r[2], c[1], c[0], c[2]
        );
    }
}

/// The three single calls of one order (`generic`, Rust `unrolled`, `c`), boxed so that
/// both groups run the same closures (one indirect call per iteration, alike for all).
struct Calls<'a> {
    order: usize,
    generic: Box<dyn FnMut() + 'a>,
    rust: Box<dyn FnMut() + 'a>,
    c: Box<dyn FnMut() + 'a>,
}

criterion_group! {
    name = benches;
    config = Criterion::default();
    targets = orders
}
criterion_main!(benches);
