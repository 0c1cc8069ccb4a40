//! Zero heap allocations per call for every kernel the benchmarks time: the generic
//! runtime kernel, the unrolled macro kernels, the C kernels through FFI and the num-dual
//! version of Algorithm 1. A counting global allocator counts, per thread, the
//! allocations made while a kernel runs.

#[path = "../benches/common/mod.rs"]
mod common;
// The macro kernels the benchmarks time (bench-kernels/).
use hmd_bench_kernels as unrolled;

use common::fixtures::{self, ChainId};
use common::num_dual_ik as nd;
use hmd_test_kit::CountingAllocator;

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

/// Allocations made by `calls` calls of `f` (after one warm-up call).
fn allocations(calls: usize, mut f: impl FnMut()) -> usize {
    f();
    hmd_test_kit::allocations(|| {
        for _ in 0..calls {
            f();
        }
    })
}

#[test]
fn the_counter_counts() {
    // The check can fail: an allocating closure is seen.
    let n = allocations(3, || {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert_eq!(n, 3);
}

macro_rules! generic_and_num_dual {
    ($($t:ty => $k:literal),*) => {
        $(
            for id in ChainId::ALL {
                let chain = fixtures::chain(id);
                let t = fixtures::target::<$k>(id);
                let n = allocations(10, || {
                    std::hint::black_box(chain.inverse_kernel::<$k>(std::hint::black_box(&t)));
                });
                assert_eq!(n, 0, "generic inverse, {id:?} order {}", $k - 1);
                let j = fixtures::joints::<$k>(id);
                let n = allocations(10, || {
                    std::hint::black_box(chain.forward_tensor::<$k>(std::hint::black_box(&j)));
                });
                assert_eq!(n, 0, "generic forward, {id:?} order {}", $k - 1);

                let lines = fixtures::axes(id).map(|(u, m)| nd::line::<$t>(u, m));
                let ndt = nd::target::<$t, $k>(&t);
                let n = allocations(10, || {
                    std::hint::black_box(nd::inverse::<$t>(&lines, std::hint::black_box(&ndt)));
                });
                assert_eq!(n, 0, "num-dual inverse, {id:?} order {}", $k - 1);
            }
        )*
    };
}

#[test]
fn generic_and_num_dual_kernels_do_not_allocate() {
    use num_dual::{Dual2, Dual2_64, Dual3, Dual3_64, Dual64};
    generic_and_num_dual!(f64 => 1, Dual64 => 2, Dual2_64 => 3, Dual3_64 => 4,
        Dual2<Dual2_64> => 5, Dual3<Dual3_64> => 7, Dual3<Dual3<Dual2_64>> => 9);
}

#[test]
fn finite_differences_do_not_allocate() {
    use common::fd;
    for id in ChainId::ALL {
        let chain = fixtures::chain(id);
        let s: [hmd_runtime::DualTensor<f64, 1>; 5] =
            fd::samples(id, 0.0, 1e-2, 2).try_into().unwrap();
        let n = allocations(10, || {
            let x: [fd::Sample; 5] = core::array::from_fn(|i| {
                fd::sample_of(&chain.inverse_kernel::<1>(std::hint::black_box(&s[i])).0)
            });
            std::hint::black_box(fd::central5(&x, 1e-2));
        });
        assert_eq!(n, 0, "finite differences, {id:?}");
    }
}

#[test]
fn c_kernels_do_not_allocate_and_agree() {
    // Orders 0 and 3 of both chains keep the C compile short in a debug test run.
    let which: Vec<(ChainId, usize)> = ChainId::ALL
        .iter()
        .flat_map(|&id| [(id, 0usize), (id, 3)])
        .collect();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("hmd_c_kernels");
    let kernels = common::c_ffi::build(&dir, &which);
    for k in &kernels {
        macro_rules! check {
            ($k:literal) => {{
                let chain = fixtures::chain(k.chain);
                let t = fixtures::target::<$k>(k.chain);
                let flat = fixtures::flat(&t);
                let mut joints = vec![0.0; 12 * $k];
                let mut status = [0u32; 2];
                let n = allocations(10, || k.ik(&flat, &mut joints, &mut status));
                assert_eq!(n, 0, "C inverse, {:?} order {}", k.chain, k.order);
                let (gj, gs) = chain.inverse_kernel::<$k>(&t);
                assert_eq!(status, gs, "C status, {:?} order {}", k.chain, k.order);
                let err = fixtures::max_rel_diff(&joints, &fixtures::flat_joints(&gj));
                assert!(
                    err < 1e-10,
                    "C vs generic {err:e}, {:?} order {}",
                    k.chain,
                    k.order
                );

                let j = fixtures::joints::<$k>(k.chain);
                let jf: Vec<f64> = j
                    .iter()
                    .flat_map(|h| h.re.c.into_iter().chain(h.du.c))
                    .collect();
                let mut out = vec![0.0; 18 * $k];
                let n = allocations(10, || k.fk(&jf, &mut out));
                assert_eq!(n, 0, "C forward, {:?} order {}", k.chain, k.order);
                let err = fixtures::max_rel_diff(&out, &fixtures::flat(&chain.forward_tensor(&j)));
                assert!(err < 1e-12, "C fk vs generic {err:e}");
            }};
        }
        match k.order {
            0 => check!(1),
            3 => check!(4),
            o => unreachable!("order {o} not built"),
        }
    }
}

/// The 18 line coordinates of the runtime-axes kernels: 3 x `[direction, moment]`.
fn axes18(id: ChainId) -> [f64; 18] {
    let mut a = [0.0; 18];
    for (i, l) in fixtures::chain(id).lines().iter().enumerate() {
        a[6 * i..6 * i + 3].copy_from_slice(&l.direction());
        a[6 * i + 3..6 * i + 6].copy_from_slice(&l.moment());
    }
    a
}

macro_rules! unrolled_checks {
    ($($o:ident => $k:literal),*) => {
        $(
            for id in ChainId::ALL {
                use unrolled::{generic_lines, paper, runtime_axes};
                let order = $k - 1;
                let chain = fixtures::chain(id);
                let t = fixtures::target::<$k>(id);
                let flat: [f64; 18 * $k] = fixtures::flat(&t).try_into().unwrap();
                let (gj, gs) = chain.inverse_kernel::<$k>(&t);
                let expected = fixtures::flat_joints(&gj);
                let jt = fixtures::joints::<$k>(id);
                let jflat: [f64; 6 * $k] = jt
                    .iter()
                    .flat_map(|h| h.re.c.into_iter().chain(h.du.c))
                    .collect::<Vec<_>>()
                    .try_into()
                    .unwrap();
                let fk_expected = fixtures::flat(&chain.forward_tensor(&jt));
                let (axes, ik, fk): (_, fn(&[f64; 18 * $k], &mut [f64; 12 * $k], &mut [u32; 2]), fn(&[f64; 6 * $k], &mut [f64; 18 * $k])) = match id {
                    ChainId::Paper => (paper::$o::AXES, paper::$o::ik_flat, paper::$o::fk_flat),
                    ChainId::Generic => (generic_lines::$o::AXES, generic_lines::$o::ik_flat, generic_lines::$o::fk_flat),
                };
                // The literal axes of the macro invocation are the fixtures' lines (the
                // macro normalizes the direction again: equal up to rounding).
                let a18 = axes18(id);
                for (i, row) in axes.iter().enumerate() {
                    let d = fixtures::max_rel_diff(&row[..], &a18[6 * i..6 * i + 6]);
                    assert!(d <= 1e-15, "{id:?} order {order}: axes of joint {} differ by {d:e}", i + 1);
                }
                let mut joints = [0.0; 12 * $k];
                let mut status = [0u32; 2];
                let n = allocations(10, || ik(std::hint::black_box(&flat), &mut joints, &mut status));
                assert_eq!(n, 0, "unrolled inverse, {id:?} order {order}");
                assert_eq!(status, gs, "unrolled status, {id:?} order {order}");
                let err = fixtures::max_rel_diff(&joints, &expected);
                assert!(err < 1e-10, "unrolled vs generic {err:e}, {id:?} order {order}");
                let mut out = [0.0; 18 * $k];
                let n = allocations(10, || fk(std::hint::black_box(&jflat), &mut out));
                assert_eq!(n, 0, "unrolled forward, {id:?} order {order}");
                let err = fixtures::max_rel_diff(&out, &fk_expected);
                assert!(err < 1e-12, "unrolled fk vs generic {err:e}, {id:?} order {order}");

                let mut joints = [0.0; 12 * $k];
                let mut status = [0u32; 2];
                let n = allocations(10, || {
                    runtime_axes::$o::ik_flat(&a18, std::hint::black_box(&flat), &mut joints, &mut status)
                });
                assert_eq!(n, 0, "runtime-axes inverse, {id:?} order {order}");
                assert_eq!(status, gs, "runtime-axes status, {id:?} order {order}");
                let err = fixtures::max_rel_diff(&joints, &expected);
                assert!(err < 1e-10, "runtime-axes vs generic {err:e}, {id:?} order {order}");
                let mut out = [0.0; 18 * $k];
                let n = allocations(10, || runtime_axes::$o::fk_flat(&a18, std::hint::black_box(&jflat), &mut out));
                assert_eq!(n, 0, "runtime-axes forward, {id:?} order {order}");
                let err = fixtures::max_rel_diff(&out, &fk_expected);
                assert!(err < 1e-12, "runtime-axes fk vs generic {err:e}, {id:?} order {order}");
            }
        )*
    };
}

#[test]
fn unrolled_kernels_do_not_allocate_and_agree() {
    unrolled_checks!(O0 => 1, O1 => 2, O2 => 3, O3 => 4, O4 => 5, O6 => 7, O8 => 9);
}

/// The sequential batch entry points allocate nothing per call: the runtime's
/// `inverse_many` / `forward_many`, the macro's `ik_many` / `fk_many` (constant and runtime
/// axes) and the C `P_ik_many` through FFI; their items equal the single calls.
#[test]
fn batch_kernels_do_not_allocate() {
    use unrolled::{paper, runtime_axes};
    const N: usize = 9;
    let id = ChainId::Paper;
    let chain = fixtures::chain(id);
    let js: Vec<[hmd_runtime::Hmd<f64, 4>; 3]> = (0..N)
        .map(|i| fixtures::joints_at::<4>(id, i as f64 * 0.1))
        .collect();
    let states: Vec<hmd_runtime::HyperState<4>> = js.iter().map(|j| chain.forward(j)).collect();
    let mut sols = vec![hmd_runtime::Solution::placeholder(); N];
    let n = allocations(10, || chain.inverse_many(&states, &mut sols).unwrap());
    assert_eq!(n, 0, "Chain3C::inverse_many");
    assert_eq!(sols[N - 1], chain.inverse(&states[N - 1]));
    let mut tensors = vec![hmd_runtime::DualTensor::zero(); N];
    let n = allocations(10, || chain.forward_many(&js, &mut tensors).unwrap());
    assert_eq!(n, 0, "Chain3C::forward_many");

    let flat: Vec<[f64; 72]> = tensors
        .iter()
        .map(|t| fixtures::flat(t).try_into().unwrap())
        .collect();
    let jflat: Vec<[f64; 24]> = js
        .iter()
        .map(|j| {
            j.iter()
                .flat_map(|h| h.re.c.into_iter().chain(h.du.c))
                .collect::<Vec<_>>()
                .try_into()
                .unwrap()
        })
        .collect();
    let (mut joints, mut status) = (vec![[0.0; 48]; N], vec![[0u32; 2]; N]);
    let n = allocations(10, || {
        paper::O3::ik_many(&flat, &mut joints, &mut status).unwrap()
    });
    assert_eq!(n, 0, "chain3c ik_many");
    let (mut one, mut s) = ([0.0; 48], [0u32; 2]);
    paper::O3::ik_flat(&flat[N - 1], &mut one, &mut s);
    // On SIMD lanes: equal to the single call to rounding.
    hmd_test_kit::assert_batch_item(
        (&one, &s),
        (&joints[N - 1], &status[N - 1]),
        15,
        1e-10,
        "ik_many item = ik_flat",
    );
    let mut out = vec![[0.0; 72]; N];
    let n = allocations(10, || paper::O3::fk_many(&jflat, &mut out).unwrap());
    assert_eq!(n, 0, "chain3c fk_many");
    let a18 = axes18(id);
    let n = allocations(10, || {
        runtime_axes::O3::ik_many(&a18, &flat, &mut joints, &mut status).unwrap()
    });
    assert_eq!(n, 0, "chain3c runtime-axes ik_many");

    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("hmd_c_kernels");
    let k = common::c_ffi::build(&dir, &[(id, 3)])[0];
    let cflat: Vec<f64> = flat.iter().flatten().copied().collect();
    let (mut cj, mut cs) = (vec![0.0; N * 48], vec![0u32; N * 2]);
    let n = allocations(10, || k.ik_many(&cflat, &mut cj, &mut cs));
    assert_eq!(n, 0, "C P_ik_many");
    let (mut one, mut s) = ([0.0; 48], [0u32; 2]);
    k.ik(&cflat[(N - 1) * 72..], &mut one, &mut s);
    assert_eq!(s[..], cs[2 * (N - 1)..], "C batch status = single call");
}
