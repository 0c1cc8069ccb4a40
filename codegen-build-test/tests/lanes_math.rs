//! `hmd_runtime::lanes`: the vector operations the Rust batch kernels run on. The exact
//! ones (`+ - * /`, `sqrt`, negation, `abs`, comparisons, select, `max`/`min`, and
//! `max_ord`/`min_ord` with an operand that is not NaN) equal the
//! scalar operation bit for bit on random, special and NaN operands; `sin`, `cos` and
//! `atan2` are within 2 ulps of std's (the C library's) over 10^6 random arguments
//! per function and range, and equal on signed zeros, infinities and NaN. Each width runs
//! only where the CPU has its instruction set (the test says when one is skipped).

#![cfg(target_arch = "x86_64")]
#![allow(unsafe_code)]

use hmd_test_kit::Rng;

/// Distance in units in the last place (both finite, same sign or tiny).
fn ulps(a: f64, b: f64) -> f64 {
    if a == b || (a.is_nan() && b.is_nan()) {
        return 0.0;
    }
    let ord = |x: f64| {
        let i = x.to_bits() as i64;
        if i < 0 {
            i64::MIN - i
        } else {
            i
        }
    };
    ord(a).wrapping_sub(ord(b)).unsigned_abs() as f64
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

const SPECIAL: [f64; 14] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    f64::MIN_POSITIVE,
    -5e-324,
    1e300,
    -3e-200,
    1647099.0,
    -2e6,
];

/// The width's operations, checked on `n` random groups of lanes plus the special values.
macro_rules! check_width {
    ($name:ident, $m:ident, $w:literal, $features:literal, $detect:expr) => {
        #[test]
        fn $name() {
            if !$detect {
                println!("skipped: this CPU lacks {}", $features);
                return;
            }
            #[target_feature(enable = $features)]
            fn run() -> (f64, f64, f64) {
                use hmd_runtime::lanes::$m as v;
                let mut rng = Rng::new($w);
                let mut worst = (0.0f64, 0.0f64, 0.0f64);
                let draw = |rng: &mut Rng, i: usize| -> f64 {
                    match i % 5 {
                        0 => rng.uniform(-4.0, 4.0),
                        1 => rng.uniform(-1e3, 1e3),
                        2 => rng.uniform(-1.6e6, 1.6e6),
                        3 => rng.uniform(-5e-4, 5e-4),
                        _ => SPECIAL[(rng.uniform(0.0, 14.0) as usize).min(13)],
                    }
                };
                for i in 0..(1_000_000 / $w) {
                    let a: [f64; $w] = core::array::from_fn(|_| draw(&mut rng, i));
                    let b: [f64; $w] = core::array::from_fn(|_| draw(&mut rng, i + 1));
                    let c: [f64; $w] =
                        core::array::from_fn(|l| if l % 3 == 0 { 0.0 } else { a[l] });
                    // An operand that is never NaN, for max_ord / min_ord.
                    let o: [f64; $w] =
                        core::array::from_fn(|l| if a[l].is_nan() { b[l].abs() } else { a[l] });
                    let o = if o.iter().any(|x| x.is_nan()) {
                        [1.5; $w]
                    } else {
                        o
                    };
                    let (va, vb, vc, vo) = (v::load(a), v::load(b), v::load(c), v::load(o));
                    let exact: [(&str, v::V, fn(f64, f64, f64) -> f64); 14] = [
                        ("add", v::add(va, vb), |a, b, _| a + b),
                        ("sub", v::sub(va, vb), |a, b, _| a - b),
                        ("mul", v::mul(va, vb), |a, b, _| a * b),
                        ("div", v::div(va, vb), |a, b, _| a / b),
                        ("sqrt", v::sqrt(va), |a, _, _| a.sqrt()),
                        ("neg", v::neg(va), |a, _, _| -a),
                        ("abs", v::abs(va), |a, _, _| a.abs()),
                        ("lt", v::lt(va, vb), |a, b, _| ((a < b) as u8).into()),
                        ("le", v::le(va, vb), |a, b, _| ((a <= b) as u8).into()),
                        ("finite", v::finite(va), |a, _, _| {
                            (a.is_finite() as u8).into()
                        }),
                        ("select", v::select(vc, va, vb), |a, b, c| {
                            if c != 0.0 {
                                a
                            } else {
                                b
                            }
                        }),
                        ("max", v::max(va, vb), |a, b, _| a.max(b)),
                        ("min", v::min(va, vb), |a, b, _| a.min(b)),
                        ("exp", v::exp(va), |a, _, _| a.exp()),
                    ];
                    for (name, got, f) in exact {
                        let got = v::store(got);
                        for l in 0..$w {
                            let want = f(a[l], b[l], c[l]);
                            // max/min of zeros of both signs may keep either sign.
                            let zeros =
                                (name == "max" || name == "min") && want == 0.0 && got[l] == 0.0;
                            assert!(
                                same(got[l], want) || zeros,
                                "{name}({:e}, {:e}) = {:e}, scalar {:e}",
                                a[l],
                                b[l],
                                got[l],
                                want
                            );
                        }
                    }
                    let ord = [
                        (
                            "max_ord",
                            v::max_ord(vo, vb),
                            v::max(vo, vb),
                            v::max(vb, vo),
                        ),
                        (
                            "min_ord",
                            v::min_ord(vo, vb),
                            v::min(vo, vb),
                            v::min(vb, vo),
                        ),
                    ];
                    for (name, got, first, second) in ord {
                        // Equal to max / min with either operand order (which may differ
                        // only in the sign of a zero).
                        let (got, first, second) =
                            (v::store(got), v::store(first), v::store(second));
                        for l in 0..$w {
                            assert!(
                                same(got[l], first[l]) || same(got[l], second[l]),
                                "{name}({:e}, {:e}) = {:e}, max/min {:e}",
                                o[l],
                                b[l],
                                got[l],
                                first[l]
                            );
                        }
                    }
                    let (s, co) = v::sincos(va);
                    let (s, co, at) = (v::store(s), v::store(co), v::store(v::atan2(va, vb)));
                    let (s1, c1) = (v::store(v::sin(va)), v::store(v::cos(va)));
                    for l in 0..$w {
                        assert!(same(s[l], s1[l]) && same(co[l], c1[l]), "sin/cos = sincos");
                        let (ws, wc, wa) = (a[l].sin(), a[l].cos(), a[l].atan2(b[l]));
                        for (name, got, want) in
                            [("sin", s[l], ws), ("cos", co[l], wc), ("atan2", at[l], wa)]
                        {
                            if !want.is_finite() || want == 0.0 || got == 0.0 || got.is_nan() {
                                assert!(
                                    same(got, want),
                                    "{name}: {:e} {:e} -> {got:e}, std {want:e}",
                                    a[l],
                                    b[l]
                                );
                            }
                        }
                        if ws.is_finite() {
                            worst.0 = worst.0.max(ulps(s[l], ws));
                            worst.1 = worst.1.max(ulps(co[l], wc));
                        }
                        if wa.is_finite() {
                            worst.2 = worst.2.max(ulps(at[l], wa));
                        }
                    }
                }
                worst
            }
            // SAFETY: the CPU has the features (checked above).
            let (s, c, a) = unsafe { run() };
            println!(
                "{} lanes: max error against std: sin {s} ulp, cos {c} ulp, atan2 {a} ulp",
                $w
            );
            assert!(
                s <= 2.0 && c <= 2.0 && a <= 2.0,
                "sin {s} cos {c} atan2 {a}"
            );
        }
    };
}

check_width!(
    four_lanes_match_the_scalar_operations,
    x4,
    4,
    "avx2,fma",
    is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
);
check_width!(
    eight_lanes_match_the_scalar_operations,
    x8,
    8,
    "avx2,fma,avx512f,avx512dq,avx512vl,avx512bw",
    hmd_runtime::x86_level() >= 4
);

/// `load_block` / `store_block` (the batch kernels' transposition by shuffles) against the
/// element-by-element definition, for every item count 1..=width and every whole block
/// of a 19-element item (a length that is not a multiple of the width).
macro_rules! check_blocks {
    ($name:ident, $m:ident, $w:literal, $features:literal, $detect:expr) => {
        #[test]
        fn $name() {
            if !$detect {
                println!("skipped: this CPU lacks {}", $features);
                return;
            }
            #[target_feature(enable = $features)]
            fn run() {
                use hmd_runtime::lanes::$m as v;
                const N: usize = 19;
                let value = |item: usize, e: usize| (100 * item + e) as f64 + 0.25;
                for m in 1..=$w {
                    let items: Vec<[f64; N]> = (0..m)
                        .map(|i| core::array::from_fn(|e| value(i, e)))
                        .collect();
                    for e in (0..=N - $w).step_by($w) {
                        let x = v::load_block(&items, e);
                        for (i, xi) in x.iter().enumerate() {
                            let lanes = v::store(*xi);
                            for (l, got) in lanes.iter().enumerate() {
                                let want = value(l.min(m - 1), e + i);
                                assert_eq!(*got, want, "m {m}, e {e}, vector {i}, lane {l}");
                            }
                        }
                        // Back into fresh items: exactly elements e..e + width change.
                        let mut out = vec![[-1.0; N]; m];
                        v::store_block(&x, &mut out, e);
                        for (l, item) in out.iter().enumerate() {
                            for (k, got) in item.iter().enumerate() {
                                let want = if (e..e + $w).contains(&k) {
                                    value(l, k)
                                } else {
                                    -1.0
                                };
                                assert_eq!(*got, want, "store: m {m}, e {e}, item {l}, {k}");
                            }
                        }
                    }
                }
            }
            // SAFETY: the CPU has the features (checked above).
            unsafe { run() };
        }
    };
}

check_blocks!(
    four_lane_blocks_transpose,
    x4,
    4,
    "avx2,fma",
    is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
);
check_blocks!(
    eight_lane_blocks_transpose,
    x8,
    8,
    "avx2,fma,avx512f,avx512dq,avx512vl,avx512bw",
    hmd_runtime::x86_level() >= 4
);
