//! The batch entry points of the generated kernels: Rust `ik_many` / `fk_many` /
//! `ik_error_many` (and `_par`) of every generated module, and the C `P_ik_many` /
//! `P_fk_many` through the bindings, for n = 0, 1, 7, 8, 9 (around the lane counts 2, 4,
//! 8) and 1000. Both run on SIMD lanes with their own vector `sin`, `cos` and `atan2`
//! (within 2 ulps of the C library's), so a batch item agrees with the single call to
//! rounding: status words identical, the coefficients of valid branches within 1e-10
//! relative (`max(1, |x|)`), the FK within 1e-13, the error estimates within 1e-8 of
//! themselves; the parallel variant equals the sequential one bit for bit, and each Rust
//! lane width (8: AVX-512, 4: AVX2, where the CPU has them) is checked on its own.
//! Mismatched lengths are errors naming the buffer; the sequential batches allocate
//! nothing (counting allocator).

use codegen_build_test::ffi;
use hmd_runtime::BatchLengthError;
use hmd_test_kit::{CountingAllocator, Rng};

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

const NS: [usize; 6] = [0, 1, 7, 8, 9, 1000];

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

fn paper_axes() -> [f64; 18] {
    let p = hmd_test_kit::paper::example();
    let mut a = [0.0; 18];
    for i in 0..3 {
        let l = hmd_runtime::Line::new(p.directions[i], p.moments[i]).unwrap();
        a[6 * i..6 * i + 3].copy_from_slice(&l.direction());
        a[6 * i + 3..6 * i + 6].copy_from_slice(&l.moment());
    }
    a
}

/// Random joint hyper-states in [-1.5, 1.5].
fn random<const L: usize>(rng: &mut Rng, n: usize) -> Vec<[f64; L]> {
    (0..n)
        .map(|_| core::array::from_fn(|_| rng.uniform(-1.5, 1.5)))
        .collect()
}

macro_rules! check_rust {
    ($($m:ident, $k:literal, $rt:tt);* $(;)?) => {$({
        use codegen_build_test::$m as g;
        const K: usize = $k;
        let mut rng = Rng::new(7 + K as u64);
        let axes = paper_axes();
        let _ = &axes; // unused by the constant-axes modules
        for n in NS {
            let fj: Vec<[f64; 6 * K]> = random(&mut rng, n);
            let mut t = vec![[0.0; 18 * K]; n];
            let mut j = vec![[0.0; 12 * K]; n];
            let mut s = vec![[0u32; 2]; n];
            let mut e = vec![[0.0; 2]; n];
            let (mut t2, mut j2, mut s2, mut e2) = (t.clone(), j.clone(), s.clone(), e.clone());
            check_rust!(@calls $rt, g, axes, fj, t, j, s, e, t2, j2, s2, e2, n);
            for i in 0..n {
                let (mut one_t, mut one_j, mut one_s, mut one_e) =
                    ([0.0; 18 * K], [0.0; 12 * K], [0u32; 2], [0.0; 2]);
                check_rust!(@single $rt, g, axes, fj[i], one_t, one_j, t[i], one_s, one_e);
                let what = format!("{} n = {n} item {i}", stringify!($m));
                let m = stringify!($m);
                assert_close(&one_t, &t[i], &[15, 15], 1e-13, &format!("{m} fk"), n, i);
                assert_eq!(one_s, s[i], "status {what}");
                assert_close(&one_j, &j[i], &one_s, 1e-10, &format!("{m} ik"), n, i);
                assert_relative(&one_e, &e[i], &one_s, 1e-8, &format!("{m} ik_error"), n, i);
                // The parallel variant (3 threads) computed the same.
                assert_eq!(bits(&t2[i]), bits(&t[i]), "fk_many_par {what}");
                assert_eq!(bits(&j2[i]), bits(&j[i]), "ik_many_par {what}");
                assert_eq!(s2[i], s[i], "ik_many_par status {what}");
                assert_eq!(bits(&e2[i]), bits(&e[i]), "ik_error_many_par {what}");
            }
        }
        // Lengths: each mismatched buffer is named, nothing is written.
        let fj: Vec<[f64; 6 * K]> = random(&mut rng, 4);
        let mut t = vec![[0.0; 18 * K]; 3];
        let mut j = vec![[0.0; 12 * K]; 4];
        let mut s = vec![[0u32; 2]; 5];
        check_rust!(@lengths $rt, g, axes, fj, t, j, s);
    })*};
    (@calls c, $g:ident, $a:ident, $fj:ident, $t:ident, $j:ident, $s:ident, $e:ident, $t2:ident, $j2:ident, $s2:ident, $e2:ident, $n:ident) => {
        let calls = hmd_test_kit::allocations(|| {
            $g::fk_many(&$fj, &mut $t).unwrap();
            $g::ik_many(&$t, &mut $j, &mut $s).unwrap();
            $g::ik_error_many(&$t, &mut $e).unwrap();
        });
        assert_eq!(calls, 0, "sequential batches allocate nothing (n = {})", $n);
        $g::fk_many_par(3, &$fj, &mut $t2).unwrap();
        $g::ik_many_par(3, &$t, &mut $j2, &mut $s2).unwrap();
        $g::ik_error_many_par(3, &$t, &mut $e2).unwrap();
    };
    (@calls r, $g:ident, $a:ident, $fj:ident, $t:ident, $j:ident, $s:ident, $e:ident, $t2:ident, $j2:ident, $s2:ident, $e2:ident, $n:ident) => {
        let calls = hmd_test_kit::allocations(|| {
            $g::fk_many(&$a, &$fj, &mut $t).unwrap();
            $g::ik_many(&$a, &$t, &mut $j, &mut $s).unwrap();
            $g::ik_error_many(&$a, &$t, &mut $e).unwrap();
        });
        assert_eq!(calls, 0, "sequential batches allocate nothing (n = {})", $n);
        $g::fk_many_par(3, &$a, &$fj, &mut $t2).unwrap();
        $g::ik_many_par(3, &$a, &$t, &mut $j2, &mut $s2).unwrap();
        $g::ik_error_many_par(3, &$a, &$t, &mut $e2).unwrap();
    };
    (@single c, $g:ident, $a:ident, $fj:expr, $ot:ident, $oj:ident, $t:expr, $os:ident, $oe:ident) => {
        $g::fk_flat(&$fj, &mut $ot);
        $g::ik_flat(&$t, &mut $oj, &mut $os);
        $g::ik_error_flat(&$t, &mut $oe);
    };
    (@single r, $g:ident, $a:ident, $fj:expr, $ot:ident, $oj:ident, $t:expr, $os:ident, $oe:ident) => {
        $g::fk_flat(&$a, &$fj, &mut $ot);
        $g::ik_flat(&$a, &$t, &mut $oj, &mut $os);
        $g::ik_error_flat(&$a, &$t, &mut $oe);
    };
    (@lengths c, $g:ident, $a:ident, $fj:ident, $t:ident, $j:ident, $s:ident) => {
        let e = $g::fk_many(&$fj, &mut $t).unwrap_err();
        assert_eq!(e, BatchLengthError { buffer: "targets", found: 3, leader: "joints", expected: 4 });
        assert_eq!(e.to_string(), "batch length mismatch: `targets` has 3 entries, but `joints` has 4 (one entry per item is needed)");
        assert!($t.iter().flatten().all(|&x| x == 0.0), "nothing written");
        let mut t4 = vec![[0.0; 18 * K]; 4];
        let e = $g::ik_many(&t4, &mut $j, &mut $s).unwrap_err();
        assert_eq!((e.buffer, e.found, e.expected), ("status", 5, 4));
        let e = $g::ik_many_par(2, &$j[..0].iter().map(|_| [0.0; 18 * K]).collect::<Vec<_>>(), &mut $j, &mut $s[..0]).unwrap_err();
        assert_eq!((e.buffer, e.found, e.expected), ("joints", 4, 0));
        let e = $g::fk_many_par(2, &$fj, &mut t4[..1]).unwrap_err();
        assert_eq!((e.buffer, e.found, e.leader), ("targets", 1, "joints"));
    };
    (@lengths r, $g:ident, $a:ident, $fj:ident, $t:ident, $j:ident, $s:ident) => {
        let e = $g::fk_many(&$a, &$fj, &mut $t).unwrap_err();
        assert_eq!(e, BatchLengthError { buffer: "targets", found: 3, leader: "joints", expected: 4 });
        let t4 = vec![[0.0; 18 * K]; 4];
        let e = $g::ik_many(&$a, &t4, &mut $j, &mut $s).unwrap_err();
        assert_eq!((e.buffer, e.found, e.expected), ("status", 5, 4));
    };
}

/// `|x - y| <= tol * |x|` for each value of a branch whose status is 15 (one value per
/// branch: the error estimates).
fn assert_relative(a: &[f64], b: &[f64], status: &[u32], tol: f64, what: &str, n: usize, i: usize) {
    for ((x, y), s) in a.iter().zip(b).zip(status) {
        if *s == 15 {
            assert!(
                (x - y).abs() <= tol * x.abs(),
                "{what} n = {n} item {i}: {x:e} {y:e}"
            );
        }
    }
}

#[test]
fn rust_batches_equal_single_calls() {
    check_rust!(
        o0c, 1, c; o0r, 1, r; o1c, 2, c; o1r, 2, r; o2c, 3, c; o2r, 3, r;
        o3c, 4, c; o3r, 4, r; o4c, 5, c; o4r, 5, r; o5c, 6, c; o5r, 6, r;
        o6c, 7, c; o6r, 7, r;
    );
}

/// `|x - y| <= tol * max(1, |x|)` for every coefficient of a branch whose status is 15
/// (`a` holds `status.len()` branches of equal length).
fn assert_close(a: &[f64], b: &[f64], status: &[u32], tol: f64, what: &str, n: usize, i: usize) {
    let per = a.len() / status.len();
    for (e, (x, y)) in a.iter().zip(b).enumerate() {
        if status[e / per] == 15 {
            assert!(
                (x - y).abs() <= tol * x.abs().max(1.0),
                "{what} n = {n} item {i} coefficient {e}: {x:e} {y:e}"
            );
        }
    }
}

#[test]
fn c_batches_equal_single_calls() {
    let mut rng = Rng::new(99);
    let axes = paper_axes();
    for n in NS {
        // paper3: order 3, constant axes.
        const K: usize = 4;
        let fj: Vec<[f64; 6 * K]> = random(&mut rng, n);
        let mut t = vec![[0.0; 18 * K]; n];
        let mut j = vec![[0.0; 12 * K]; n];
        let mut s = vec![[0u32; 2]; n];
        let calls = hmd_test_kit::allocations(|| {
            ffi::paper3_fk_many(&fj, &mut t).unwrap();
            ffi::paper3_ik_many(&t, &mut j, &mut s).unwrap();
        });
        assert_eq!(calls, 0, "C batch wrappers allocate nothing");
        for i in 0..n {
            let (mut ot, mut oj, mut os) = ([0.0; 18 * K], [0.0; 12 * K], [0u32; 2]);
            ffi::paper3_fk(&fj[i], &mut ot);
            ffi::paper3_ik(&t[i], &mut oj, &mut os);
            // The C batch runs on vector lanes with its own sin, cos and atan2 (2 ulps
            // from the C library's): items agree with the single call to rounding.
            assert_close(&ot, &t[i], &[15, 15], 1e-13, "paper3 fk", n, i);
            assert_eq!(os, s[i], "paper3 status n = {n} item {i}");
            assert_close(&oj, &j[i], &os, 1e-10, "paper3 ik", n, i);
        }
        // rt2: order 2, runtime axes.
        const K2: usize = 3;
        let fj: Vec<[f64; 6 * K2]> = random(&mut rng, n);
        let mut t = vec![[0.0; 18 * K2]; n];
        let mut j = vec![[0.0; 12 * K2]; n];
        let mut s = vec![[0u32; 2]; n];
        ffi::rt2_fk_many(&axes, &fj, &mut t).unwrap();
        ffi::rt2_ik_many(&axes, &t, &mut j, &mut s).unwrap();
        for i in 0..n {
            let (mut ot, mut oj, mut os) = ([0.0; 18 * K2], [0.0; 12 * K2], [0u32; 2]);
            ffi::rt2_fk(&axes, &fj[i], &mut ot);
            ffi::rt2_ik(&axes, &t[i], &mut oj, &mut os);
            // The C batch runs on vector lanes with its own sin, cos and atan2 (2 ulps
            // from the C library's): items agree with the single call to rounding.
            assert_close(&ot, &t[i], &[15, 15], 1e-13, "rt2 fk", n, i);
            assert_eq!(os, s[i], "rt2 status n = {n} item {i}");
            assert_close(&oj, &j[i], &os, 1e-10, "rt2 ik", n, i);
        }
    }
    let t = vec![[0.0; 72]; 2];
    let (mut j, mut s) = (vec![[0.0; 48]; 2], vec![[0u32; 2]; 1]);
    let e = ffi::paper3_ik_many(&t, &mut j, &mut s).unwrap_err();
    assert_eq!(
        (e.buffer, e.found, e.leader, e.expected),
        ("status", 1, "targets", 2)
    );
}

/// Each Rust lane width on its own (the block functions the batch dispatches to, called
/// on chunks of their width where the CPU has the instruction set), against the single
/// call; and the batch (emitted with `lanes_in_debug`, so it dispatches to them in this
/// debug build too) equals the widest block the CPU runs, bit for bit.
/// Every 17th item from the fourth on gets a NaN or infinite entry: the status bound's
/// maxima see it, and the emitters drop the NaN test of a max whose other operand is never
/// NaN, so the lanes and the single call must agree on these items too.
#[cfg(target_arch = "x86_64")]
fn poison<const L: usize>(targets: &mut [[f64; L]]) {
    for i in (3..targets.len()).step_by(17) {
        targets[i][(i * 7) % L] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][(i / 17) % 3];
    }
}

#[cfg(target_arch = "x86_64")]
macro_rules! check_widths {
    ($($m:ident, $k:literal);* $(;)?) => {$({
        use codegen_build_test::lanes::$m as g;
        const K: usize = $k;
        let mut rng = Rng::new(70 + K as u64);
        let n = 203;
        let fj: Vec<[f64; 6 * K]> = random(&mut rng, n);
        let mut t = vec![[0.0; 18 * K]; n];
        g::fk_many(&fj, &mut t).unwrap();
        let fk_t = t.clone();
        poison(&mut t);
        let (mut j, mut s) = (vec![[0.0; 12 * K]; n], vec![[0u32; 2]; n]);
        g::ik_many(&t, &mut j, &mut s).unwrap();
        let level = hmd_runtime::x86_level();
        let mut widest = None;
        for (width, need) in [(8usize, 4u8), (4, 3)] {
            if level < need {
                println!("{}: {width} lanes skipped (x86 level {level})", stringify!($m));
                continue;
            }
            let (mut tw, mut jw, mut sw) =
                (vec![[0.0; 18 * K]; n], vec![[0.0; 12 * K]; n], vec![[0u32; 2]; n]);
            let calls = hmd_test_kit::allocations(|| {
                for (f, tc) in fj.chunks(width).zip(tw.chunks_mut(width)) {
                    // SAFETY: the CPU has the block's instruction set (x86_level above).
                    unsafe {
                        if width == 8 {
                            g::__fk_block8(f, tc);
                        } else {
                            g::__fk_block4(f, tc);
                        }
                    }
                }
            });
            let (fk_tw, mut tw) = (tw.clone(), tw);
            poison(&mut tw);
            let calls = calls + hmd_test_kit::allocations(|| {
                for (tc, (jc, sc)) in tw.chunks(width).zip(jw.chunks_mut(width).zip(sw.chunks_mut(width))) {
                    // SAFETY: as above.
                    unsafe {
                        if width == 8 {
                            g::__ik_block8(tc, jc, sc);
                        } else {
                            g::__ik_block4(tc, jc, sc);
                        }
                    }
                }
            });
            assert_eq!(calls, 0, "the {width}-lane blocks allocate nothing");
            for i in 0..n {
                let (mut ot, mut oj, mut os) = ([0.0; 18 * K], [0.0; 12 * K], [0u32; 2]);
                g::fk_flat(&fj[i], &mut ot);
                g::ik_flat(&tw[i], &mut oj, &mut os);
                let what = format!("{} {width} lanes", stringify!($m));
                assert_close(&ot, &fk_tw[i], &[15, 15], 1e-13, &format!("{what} fk"), n, i);
                assert_eq!(os, sw[i], "{what} status item {i}");
                assert_close(&oj, &jw[i], &os, 1e-10, &format!("{what} ik"), n, i);
            }
            // The batch calls the widest block the CPU runs.
            if widest.is_none() {
                widest = Some(width);
                for i in 0..n {
                    assert_eq!(bits(&fk_tw[i]), bits(&fk_t[i]), "fk_many = the {width}-lane blocks");
                    assert_eq!(bits(&jw[i]), bits(&j[i]), "ik_many = the {width}-lane blocks");
                    assert_eq!(sw[i], s[i]);
                }
            }
        }
    })*};
}

#[cfg(target_arch = "x86_64")]
#[test]
fn each_rust_lane_width_equals_single_calls() {
    // Unoptimized, every temporary of a lanes body is a vector on the stack: a thread with
    // room for them.
    std::thread::Builder::new()
        .stack_size(512 << 20)
        .spawn(|| {
            check_widths!(o0c, 1; o1c, 2; o3c, 4; o6c, 7);
        })
        .unwrap()
        .join()
        .unwrap();
}
