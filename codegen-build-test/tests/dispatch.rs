//! The run-time dispatch of the generated Rust single calls: `ik_flat`, `fk_flat` and
//! `ik_error_flat` (on this CPU the copy `hmd_runtime::x86_level` chooses: AVX-512 where
//! it exists and the kernel has lanes, else AVX2 + FMA where it exists) compute the same
//! bits as the baseline body they wrap (`__*_flat_body`), at orders 0-6 with constant and
//! runtime axes.

use hmd_test_kit::Rng;

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

macro_rules! check {
    ($($($m:ident)::+, $k:literal, $rt:tt);* $(;)?) => {$({
        // One thread per module with a large stack: the bodies are `#[inline(always)]`,
        // so in a debug build this closure's frame holds three whole kernel frames.
        std::thread::Builder::new().stack_size(64 << 20).spawn(|| {
        use codegen_build_test::$($m)::+ as g;
        const K: usize = $k;
        let mut rng = Rng::new(40 + K as u64);
        let axes = hmd_test_kit::paper::example().axes_flat();
        let _ = &axes;
        for case in 0..50 {
            let fj: [f64; 6 * K] = core::array::from_fn(|_| rng.uniform(-1.5, 1.5));
            let (mut t, mut t0) = ([0.0; 18 * K], [0.0; 18 * K]);
            let (mut j, mut j0, mut s, mut s0) = ([0.0; 12 * K], [0.0; 12 * K], [0u32; 2], [0u32; 2]);
            let (mut e, mut e0) = ([0.0; 2], [0.0; 2]);
            check!(@calls $rt, g, axes, fj, t, t0, j, j0, s, s0, e, e0);
            let what = format!("{} case {case}", stringify!($($m)::+));
            assert_eq!(bits(&t), bits(&t0), "fk {what}");
            assert_eq!(bits(&j), bits(&j0), "ik {what}");
            assert_eq!(s, s0, "status {what}");
            assert_eq!(bits(&e), bits(&e0), "ik_error {what}");
        }
        }).expect("spawn").join().expect("the module's checks pass");
    })*};
    (@calls c, $g:ident, $a:ident, $fj:ident, $t:ident, $t0:ident, $j:ident, $j0:ident, $s:ident, $s0:ident, $e:ident, $e0:ident) => {
        $g::fk_flat(&$fj, &mut $t);
        $g::__fk_flat_body(&$fj, &mut $t0);
        $g::ik_flat(&$t, &mut $j, &mut $s);
        $g::__ik_flat_body(&$t, &mut $j0, &mut $s0);
        $g::ik_error_flat(&$t, &mut $e);
        $g::__ik_error_flat_body(&$t, &mut $e0);
    };
    (@calls r, $g:ident, $a:ident, $fj:ident, $t:ident, $t0:ident, $j:ident, $j0:ident, $s:ident, $s0:ident, $e:ident, $e0:ident) => {
        $g::fk_flat(&$a, &$fj, &mut $t);
        $g::__fk_flat_body(&$a, &$fj, &mut $t0);
        $g::ik_flat(&$a, &$t, &mut $j, &mut $s);
        $g::__ik_flat_body(&$a, &$t, &mut $j0, &mut $s0);
        $g::ik_error_flat(&$a, &$t, &mut $e);
        $g::__ik_error_flat_body(&$a, &$t, &mut $e0);
    };
}

#[test]
fn dispatched_copies_compute_the_baseline_bits() {
    println!("x86 level {}", hmd_runtime::x86_level());
    check!(
        o0c, 1, c; o0r, 1, r; o1c, 2, c; o1r, 2, r; o2c, 3, c; o2r, 3, r;
        o3c, 4, c; o3r, 4, r; o4c, 5, c; o4r, 5, r; o5c, 6, c; o5r, 6, r;
        o6c, 7, c; o6r, 7, r;
        // With lanes compiled in this debug build too: the x86-64-v4 copy beside them.
        lanes::o0c, 1, c; lanes::o1c, 2, c; lanes::o3c, 4, c; lanes::o6c, 7, c;
    );
}

#[test]
fn x86_level_matches_the_cpu() {
    let level = hmd_runtime::x86_level();
    #[cfg(target_arch = "x86_64")]
    {
        let v3 = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
        assert_eq!(level >= 3, v3, "level {level}");
        let v4 = v3
            && ["avx512f", "avx512dq", "avx512vl", "avx512bw"]
                .iter()
                .all(|f| match *f {
                    "avx512f" => std::is_x86_feature_detected!("avx512f"),
                    "avx512dq" => std::is_x86_feature_detected!("avx512dq"),
                    "avx512vl" => std::is_x86_feature_detected!("avx512vl"),
                    _ => std::is_x86_feature_detected!("avx512bw"),
                });
        assert_eq!(level == 4, v4, "level {level}");
    }
    #[cfg(not(target_arch = "x86_64"))]
    assert_eq!(level, 0);
}
