//! SIMD lanes for the generated batch kernels (x86-64 only): one module per width, each a
//! vector type `V` and the operations of the IR on it, every one a safe
//! `#[target_feature]` function that the generated lanes bodies (compiled for the same
//! features) inline. [`x4`]: 4 lanes of `f64` in AVX2 registers (with FMA enabled, not
//! used: every operation rounds as the scalar one); [`x8`]: 8 lanes in AVX-512 registers.
//!
//! Each operation is the scalar operation lane by lane, bit for bit: `+ - * /`, `sqrt`,
//! negation, `abs`, comparisons (flags `1.0` / `0.0`), the select, `max`/`min` (a NaN
//! operand yields the other one, as `f64::max`; the sign of a zero result may differ;
//! `max_ord`/`min_ord` the same in one instruction where the first operand is never NaN).
//! `sin`, `cos` and `atan2` are the vector kernels of the C lanes (fdlibm's polynomials on
//! a Cody-Waite reduction, exact for |x| <= 1647099, other lanes calling the scalar
//! function; Cephes' rational arctangent), within a few ulps of the C library's
//! (`tests/lanes_math.rs`). `exp` and `ln` call the scalar function per lane.
//! `load_block` / `store_block` move whole blocks of a batch's items into and out of
//! lanes: one load or store per item and a width x width transposition by shuffles.
//!
//! Used by the code `hmd-codegen` emits; not meant to be called by hand. Needs Rust 1.89
//! (the rest of the crate 1.85): with an older compiler the module is left out.
//!
//! # Safety
//!
//! Every function is safe to call from code compiled with its module's target features
//! (the generated lanes bodies); from anywhere else the call is `unsafe`, and sound only
//! on a CPU that has those features (`hmd_runtime::x86_level() >= 3` for [`x4`], `>= 4`
//! for [`x8`]).
//!
//! ```
//! # #[cfg(target_arch = "x86_64")]
//! # {
//! if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
//!     // The operations are safe inside `#[target_feature(enable = "avx2,fma")]` code;
//!     // outside it, calling one is `unsafe` (the caller checked the CPU).
//!     let s = unsafe { hmd_runtime::lanes::x4::sin(hmd_runtime::lanes::x4::load([0.0, 1.0, 2.0, 3.0])) };
//!     let out = unsafe { hmd_runtime::lanes::x4::store(s) };
//!     assert!((out[1] - 1f64.sin()).abs() <= 4.0 * f64::EPSILON);
//! }
//! # }
//! ```

use crate::Real;

/// The operations written once for every width in terms of the width's primitives
/// (`splat`, `add`, ..., the mask type `M`, `cmp_*`, `sel`, `mor`, `mand`).
macro_rules! vector_math {
    ($feat:literal, $w:literal) => {
        /// Lanes in this width.
        pub const WIDTH: usize = $w;

        /// `a - b`.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn sub(a: V, b: V) -> V {
            sub_(a, b)
        }

        /// `-a` (the sign bit flipped).
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn neg(a: V) -> V {
            xor_(a, splat(-0.0))
        }

        /// `|a|` (the sign bit cleared).
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn abs(a: V) -> V {
            andnot_(splat(-0.0), a)
        }

        /// `1.0` where `a < b`, else `0.0`.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn lt(a: V, b: V) -> V {
            flag(cmp_lt(a, b))
        }

        /// `1.0` where `a <= b`, else `0.0`.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn le(a: V, b: V) -> V {
            flag(cmp_le(a, b))
        }

        /// `1.0` where `a` is neither infinite nor NaN, else `0.0`.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn finite(a: V) -> V {
            flag(cmp_le(abs(a), splat(f64::MAX)))
        }

        /// `a` where `c != 0` (NaN included), else `b`.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn select(c: V, a: V, b: V) -> V {
            sel(cmp_ne(c, splat(0.0)), a, b)
        }

        /// `f64::max` lane by lane: a NaN operand yields the other one (`a` where both
        /// are equal, zeros of either sign included).
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn max(a: V, b: V) -> V {
            max_(a, b)
        }

        /// `f64::min` lane by lane: a NaN operand yields the other one (`a` where both
        /// are equal).
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn min(a: V, b: V) -> V {
            min_(a, b)
        }

        /// `f64::max` lane by lane where `a` is never NaN (the emitter proves it:
        /// `hmd_codegen::Graph::never_nan`): one max instruction, `a` where `b` is NaN or
        /// both are equal, as [`max`]. A NaN `a` gives NaN.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn max_ord(a: V, b: V) -> V {
            max_ord_(a, b)
        }

        /// `f64::min` lane by lane where `a` is never NaN (see [`max_ord`]).
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn min_ord(a: V, b: V) -> V {
            min_ord_(a, b)
        }

        /// Elements `e..e + WIDTH` of up to `WIDTH` items as lanes: vector `i` holds
        /// `items[l][e + i]` in lane `l`, the last item repeated in the lanes past
        /// `items.len()`. One load per item and a transposition by shuffles, instead of
        /// `WIDTH` element moves per vector. Needs at least one item and `e + WIDTH <= N`.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn load_block<const N: usize>(items: &[[f64; N]], e: usize) -> [V; WIDTH] {
            let last = items.len() - 1;
            let mut rows = [splat(0.0); WIDTH];
            for (l, row) in rows.iter_mut().enumerate() {
                let item = &items[l.min(last)];
                let mut a = [0.0; WIDTH];
                a.copy_from_slice(&item[e..e + WIDTH]);
                *row = load(a);
            }
            transpose(rows)
        }

        /// The inverse of [`load_block`]: lane `l` of `x[i]` to `items[l][e + i]`, for
        /// every item (at most `WIDTH`) and `i < WIDTH`. Needs `x.len() >= WIDTH` and
        /// `e + WIDTH <= N`.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn store_block<const N: usize>(x: &[V], items: &mut [[f64; N]], e: usize) {
            let mut block = [splat(0.0); WIDTH];
            block.copy_from_slice(&x[..WIDTH]);
            for (item, row) in items.iter_mut().zip(transpose(block)) {
                item[e..e + WIDTH].copy_from_slice(&store(row));
            }
        }

        /// `c[0] + z (c[1] + z (c[2] + ...))` (Horner's rule, no FMA).
        #[target_feature(enable = $feat)]
        #[inline]
        fn poly<const N: usize>(z: V, c: [f64; N]) -> V {
            let mut acc = splat(c[N - 1]);
            for &ci in c[..N - 1].iter().rev() {
                acc = add(splat(ci), mul(z, acc));
            }
            acc
        }

        /// `f(x)` lane by lane (the scalar function).
        #[target_feature(enable = $feat)]
        #[inline]
        fn lanewise(x: V, f: fn(f64) -> f64) -> V {
            let mut a = store(x);
            for v in a.iter_mut() {
                *v = f(*v);
            }
            load(a)
        }

        /// `exp` lane by lane (the scalar function).
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn exp(x: V) -> V {
            lanewise(x, <f64 as Real>::exp)
        }

        /// `ln` lane by lane (the scalar function).
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn ln(x: V) -> V {
            lanewise(x, <f64 as Real>::ln)
        }

        /// `(sin x, cos x)`: fdlibm's kernels on a three-part Cody-Waite reduction by pi/2,
        /// exact for |x| <= 1647099; other lanes (NaN and infinities too) call the scalar
        /// functions.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn sincos(x: V) -> (V, V) {
            // x * 2/pi + 1.5 * 2^52: the nearest integer q in the low mantissa bits.
            let shifted = add(
                mul(x, splat(6.36619772367581382433e-01)),
                splat(6755399441055744.0),
            );
            let kd = sub(shifted, splat(6755399441055744.0));
            let r = sub(
                sub(
                    sub(x, mul(kd, splat(1.57079632673412561417e+00))),
                    mul(kd, splat(6.07710050630396597660e-11)),
                ),
                mul(kd, splat(2.02226624871116645580e-21)),
            );
            let z = mul(r, r);
            let c = splat;
            let ps = poly(
                z,
                [
                    8.33333333332248946124e-03,
                    -1.98412698298579493134e-04,
                    2.75573137070700676789e-06,
                    -2.50507602534068634195e-08,
                    1.58969099521155010221e-10,
                ],
            );
            let sr = add(
                r,
                mul(mul(z, r), add(c(-1.66666666666666324348e-01), mul(z, ps))),
            );
            let pc = mul(
                z,
                poly(
                    z,
                    [
                        4.16666666666666019037e-02,
                        -1.38888888888741095749e-03,
                        2.48015872894767294178e-05,
                        -2.75573143513906633035e-07,
                        2.08757232129817482790e-09,
                        -1.13596475577881948265e-11,
                    ],
                ),
            );
            let hz = mul(c(0.5), z);
            let w = sub(c(1.0), hz);
            let cr = add(w, add(sub(sub(c(1.0), w), hz), mul(z, pc)));
            // Quadrant q: odd q swaps sin and cos; bit 1 of q (of q + 1) negates sin (cos).
            let (odd, s_sign, c_sign) = quadrant(shifted);
            let so = xor_(sel(odd, cr, sr), s_sign);
            let so = sel(cmp_eq(x, c(0.0)), x, so); // sin(-0) = -0
            let co = xor_(sel(odd, sr, cr), c_sign);
            let big = cmp_nle(abs(x), c(1647099.0));
            if any(big) {
                let (xs, mut sa, mut ca) = (store(x), store(so), store(co));
                for l in 0..$w {
                    if !(xs[l].abs() <= 1647099.0) {
                        sa[l] = <f64 as Real>::sin(xs[l]);
                        ca[l] = <f64 as Real>::cos(xs[l]);
                    }
                }
                return (load(sa), load(ca));
            }
            (so, co)
        }

        /// `sin x` (see [`sincos`]).
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn sin(x: V) -> V {
            sincos(x).0
        }

        /// `cos x` (see [`sincos`]).
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn cos(x: V) -> V {
            sincos(x).1
        }

        /// `atan2(y, x)`: Cephes' rational arctangent of t on [0, 0.66], above that
        /// pi/4 + atan((t - 1) / (t + 1)); the octant and quadrant fixed by masks; signed
        /// zeros, infinities and NaN as the C library's.
        #[target_feature(enable = $feat)]
        #[inline]
        pub fn atan2(y: V, x: V) -> V {
            let c = splat;
            let (ax, ay) = (abs(x), abs(y));
            let swap = cmp_lt(ax, ay);
            let (num, den) = (sel(swap, ax, ay), sel(swap, ay, ax));
            // 0/0 -> 0 (atan2 of zeros), inf/inf -> 1 (pi/4).
            let t = div(num, den);
            let t = sel(cmp_eq(den, c(0.0)), c(0.0), t);
            let t = sel(cmp_eq(num, c(f64::INFINITY)), c(1.0), t);
            let hi = cmp_lt(c(0.66), t);
            let u = sel(hi, div(sub(t, c(1.0)), add(t, c(1.0))), t);
            let z = mul(u, u);
            let pn = poly(
                z,
                [
                    -6.485021904942025371773e+01,
                    -1.228866684490136173410e+02,
                    -7.500855792314704667340e+01,
                    -1.615753718733365076637e+01,
                    -8.750608600031904122785e-01,
                ],
            );
            let pd = poly(
                z,
                [
                    1.945506571482613964425e+02,
                    4.853903996359136964868e+02,
                    4.328810604912902668951e+02,
                    1.650270098316988542046e+02,
                    2.485846490142306297962e+01,
                    1.0,
                ],
            );
            let at = add(u, mul(u, div(mul(z, pn), pd)));
            let a = sel(
                hi,
                add(
                    c(7.85398163397448278999e-01),
                    add(at, c(3.061616997868382943065e-17)),
                ),
                at,
            );
            // Undo the swap, then the quadrant of x, then the sign of y.
            let a = sel(
                swap,
                add(
                    sub(c(1.57079632679489655800e+00), a),
                    c(6.123233995736765886130e-17),
                ),
                a,
            );
            let xneg = mor(cmp_lt(x, c(0.0)), mand(cmp_eq(x, c(0.0)), sign_set(x)));
            let a = sel(
                xneg,
                add(
                    sub(c(3.14159265358979311600e+00), a),
                    c(1.224646799147353177226e-16),
                ),
                a,
            );
            let a = or_(a, and_(y, c(-0.0)));
            // NaN in, NaN out.
            sel(mor(cmp_unord(x, x), cmp_unord(y, y)), add(x, y), a)
        }
    };
}

/// Marks each function `#[target_feature(enable = $feat)] #[inline]`: the primitives of
/// one width, all compiled for its features.
macro_rules! with_features {
    ($feat:literal; $($(#[$m:meta])* $vis:vis fn $name:ident($($arg:ident: $t:ty),*) -> $r:ty $body:block)*) => {
        $(
            $(#[$m])*
            #[target_feature(enable = $feat)]
            #[inline]
            $vis fn $name($($arg: $t),*) -> $r $body
        )*
    };
}

/// 4 lanes of `f64` in AVX2 registers (`avx2,fma`).
#[cfg(target_arch = "x86_64")]
#[clippy::msrv = "1.89"]
#[allow(
    clippy::excessive_precision,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::missing_safety_doc,
    clippy::approx_constant
)]
pub mod x4 {
    use super::Real;
    use core::arch::x86_64::*;

    /// 4 lanes of `f64`.
    pub type V = __m256d;
    /// A lane mask (all bits set where true).
    type M = __m256d;

    vector_math!("avx2,fma", 4);

    with_features! { "avx2,fma";

        /// `x` in every lane.
        pub fn splat(x: f64) -> V {
            _mm256_set1_pd(x)
        }
        /// The lanes `a[0], ..., a[3]`.
        pub fn load(a: [f64; 4]) -> V {
            _mm256_setr_pd(a[0], a[1], a[2], a[3])
        }
        /// The lanes as an array.
        pub fn store(v: V) -> [f64; 4] {
            let (lo, hi) = (_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v));
            [
                _mm_cvtsd_f64(lo),
                _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo)),
                _mm_cvtsd_f64(hi),
                _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi)),
            ]
        }
        /// The 4 x 4 matrix of the rows `r` transposed: lane `l` of result `i` is lane `i`
        /// of `r[l]`.
        pub fn transpose(r: [V; 4]) -> [V; 4] {
            let (t0, t1) = (_mm256_unpacklo_pd(r[0], r[1]), _mm256_unpackhi_pd(r[0], r[1]));
            let (t2, t3) = (_mm256_unpacklo_pd(r[2], r[3]), _mm256_unpackhi_pd(r[2], r[3]));
            [
                _mm256_permute2f128_pd::<0x20>(t0, t2),
                _mm256_permute2f128_pd::<0x20>(t1, t3),
                _mm256_permute2f128_pd::<0x31>(t0, t2),
                _mm256_permute2f128_pd::<0x31>(t1, t3),
            ]
        }
        /// `a + b`.
        pub fn add(a: V, b: V) -> V {
            _mm256_add_pd(a, b)
        }
        fn sub_(a: V, b: V) -> V {
            _mm256_sub_pd(a, b)
        }
        // `maxpd(b, a)` is `a` where either operand is NaN or both are equal, else the
        // larger: with `b` where `a` is NaN, `f64::max` (one compare and one blend).
        fn max_(a: V, b: V) -> V {
            sel(cmp_unord(a, a), b, _mm256_max_pd(b, a))
        }
        fn min_(a: V, b: V) -> V {
            sel(cmp_unord(a, a), b, _mm256_min_pd(b, a))
        }
        fn max_ord_(a: V, b: V) -> V {
            _mm256_max_pd(b, a)
        }
        fn min_ord_(a: V, b: V) -> V {
            _mm256_min_pd(b, a)
        }
        /// `a * b`.
        pub fn mul(a: V, b: V) -> V {
            _mm256_mul_pd(a, b)
        }
        /// `a / b`.
        pub fn div(a: V, b: V) -> V {
            _mm256_div_pd(a, b)
        }
        /// `sqrt(a)` (correctly rounded, as the scalar one).
        pub fn sqrt(a: V) -> V {
            _mm256_sqrt_pd(a)
        }
        fn xor_(a: V, b: V) -> V {
            _mm256_xor_pd(a, b)
        }
        fn and_(a: V, b: V) -> V {
            _mm256_and_pd(a, b)
        }
        fn or_(a: V, b: V) -> V {
            _mm256_or_pd(a, b)
        }
        fn andnot_(a: V, b: V) -> V {
            _mm256_andnot_pd(a, b)
        }
        fn cmp_lt(a: V, b: V) -> M {
            _mm256_cmp_pd::<_CMP_LT_OQ>(a, b)
        }
        fn cmp_le(a: V, b: V) -> M {
            _mm256_cmp_pd::<_CMP_LE_OQ>(a, b)
        }
        fn cmp_eq(a: V, b: V) -> M {
            _mm256_cmp_pd::<_CMP_EQ_OQ>(a, b)
        }
        /// Not equal, or unordered (as `!=`).
        fn cmp_ne(a: V, b: V) -> M {
            _mm256_cmp_pd::<_CMP_NEQ_UQ>(a, b)
        }
        /// Not `a <= b` (NaN included).
        fn cmp_nle(a: V, b: V) -> M {
            _mm256_cmp_pd::<_CMP_NLE_UQ>(a, b)
        }
        fn cmp_unord(a: V, b: V) -> M {
            _mm256_cmp_pd::<_CMP_UNORD_Q>(a, b)
        }
        /// `a` where `m`, else `b`.
        fn sel(m: M, a: V, b: V) -> V {
            _mm256_blendv_pd(b, a, m)
        }
        fn mor(a: M, b: M) -> M {
            _mm256_or_pd(a, b)
        }
        fn mand(a: M, b: M) -> M {
            _mm256_and_pd(a, b)
        }
        fn any(m: M) -> bool {
            _mm256_movemask_pd(m) != 0
        }
        fn flag(m: M) -> V {
            _mm256_and_pd(m, _mm256_set1_pd(1.0))
        }
        /// Where the sign bit of `x` is set.
        fn sign_set(x: V) -> M {
            _mm256_castsi256_pd(_mm256_cmpgt_epi64(
                _mm256_setzero_si256(),
                _mm256_castpd_si256(x),
            ))
        }
        /// From `x * 2/pi + 1.5 * 2^52`: (q odd, sin's sign bit, cos's sign bit).
        fn quadrant(shifted: V) -> (M, V, V) {
            let q = _mm256_castpd_si256(shifted);
            let one = _mm256_set1_epi64x(1);
            let odd = _mm256_cmpeq_epi64(_mm256_and_si256(q, one), one);
            let s = _mm256_slli_epi64::<63>(_mm256_srli_epi64::<1>(q));
            let c = _mm256_slli_epi64::<63>(_mm256_srli_epi64::<1>(_mm256_add_epi64(q, one)));
            (
                _mm256_castsi256_pd(odd),
                _mm256_castsi256_pd(s),
                _mm256_castsi256_pd(c),
            )
        }
    }
}

/// 8 lanes of `f64` in AVX-512 registers (`avx512f,avx512dq,avx512vl,avx512bw` besides
/// `avx2,fma`: x86-64-v4).
#[cfg(target_arch = "x86_64")]
#[clippy::msrv = "1.89"]
#[allow(
    clippy::excessive_precision,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::missing_safety_doc,
    clippy::approx_constant
)]
pub mod x8 {
    use super::Real;
    use core::arch::x86_64::*;

    /// 8 lanes of `f64`.
    pub type V = __m512d;
    /// A lane mask (one bit per lane).
    type M = __mmask8;

    vector_math!("avx2,fma,avx512f,avx512dq,avx512vl,avx512bw", 8);

    with_features! { "avx2,fma,avx512f,avx512dq,avx512vl,avx512bw";

        /// `x` in every lane.
        pub fn splat(x: f64) -> V {
            _mm512_set1_pd(x)
        }
        /// The lanes `a[0], ..., a[7]`.
        pub fn load(a: [f64; 8]) -> V {
            _mm512_setr_pd(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7])
        }
        /// The lanes as an array.
        pub fn store(v: V) -> [f64; 8] {
            let mut out = [0.0; 8];
            for (half, o) in [_mm512_castpd512_pd256(v), _mm512_extractf64x4_pd::<1>(v)]
                .into_iter()
                .zip(out.chunks_exact_mut(4))
            {
                let (lo, hi) = (
                    _mm256_castpd256_pd128(half),
                    _mm256_extractf128_pd::<1>(half),
                );
                o[0] = _mm_cvtsd_f64(lo);
                o[1] = _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo));
                o[2] = _mm_cvtsd_f64(hi);
                o[3] = _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi));
            }
            out
        }
        /// The 8 x 8 matrix of the rows `r` transposed: lane `l` of result `i` is lane `i`
        /// of `r[l]`. Pairs of rows interleaved, then 128-bit blocks gathered twice.
        pub fn transpose(r: [V; 8]) -> [V; 8] {
            let mut t = [_mm512_setzero_pd(); 8];
            for p in 0..4 {
                t[2 * p] = _mm512_unpacklo_pd(r[2 * p], r[2 * p + 1]);
                t[2 * p + 1] = _mm512_unpackhi_pd(r[2 * p], r[2 * p + 1]);
            }
            // t[2p + h] holds rows 2p, 2p + 1 at the elements 2j + h of 128-bit block j.
            let even = |a: V, b: V| _mm512_shuffle_f64x2::<0b10_00_10_00>(a, b);
            let odd = |a: V, b: V| _mm512_shuffle_f64x2::<0b11_01_11_01>(a, b);
            // u[4q + 2s + h]: rows 4q..4q + 3 of element 2s + h (blocks 0, 2) and
            // 2s + h + 4 (blocks 1, 3).
            let mut u = [_mm512_setzero_pd(); 8];
            for q in 0..2 {
                for h in 0..2 {
                    let (a, b) = (t[4 * q + h], t[4 * q + 2 + h]);
                    u[4 * q + h] = even(a, b);
                    u[4 * q + 2 + h] = odd(a, b);
                }
            }
            let mut o = [_mm512_setzero_pd(); 8];
            for s in 0..2 {
                for h in 0..2 {
                    let (a, b) = (u[2 * s + h], u[4 + 2 * s + h]);
                    o[2 * s + h] = even(a, b);
                    o[2 * s + h + 4] = odd(a, b);
                }
            }
            o
        }
        /// `a + b`.
        pub fn add(a: V, b: V) -> V {
            _mm512_add_pd(a, b)
        }
        fn sub_(a: V, b: V) -> V {
            _mm512_sub_pd(a, b)
        }
        // `maxpd(b, a)` where `a` is ordered, `b` elsewhere (see x4): one masked max.
        fn max_(a: V, b: V) -> V {
            _mm512_mask_max_pd(b, _mm512_cmp_pd_mask::<_CMP_ORD_Q>(a, a), b, a)
        }
        fn min_(a: V, b: V) -> V {
            _mm512_mask_min_pd(b, _mm512_cmp_pd_mask::<_CMP_ORD_Q>(a, a), b, a)
        }
        fn max_ord_(a: V, b: V) -> V {
            _mm512_max_pd(b, a)
        }
        fn min_ord_(a: V, b: V) -> V {
            _mm512_min_pd(b, a)
        }
        /// `a * b`.
        pub fn mul(a: V, b: V) -> V {
            _mm512_mul_pd(a, b)
        }
        /// `a / b`.
        pub fn div(a: V, b: V) -> V {
            _mm512_div_pd(a, b)
        }
        /// `sqrt(a)` (correctly rounded, as the scalar one).
        pub fn sqrt(a: V) -> V {
            _mm512_sqrt_pd(a)
        }
        fn xor_(a: V, b: V) -> V {
            _mm512_xor_pd(a, b)
        }
        fn and_(a: V, b: V) -> V {
            _mm512_and_pd(a, b)
        }
        fn or_(a: V, b: V) -> V {
            _mm512_or_pd(a, b)
        }
        fn andnot_(a: V, b: V) -> V {
            _mm512_andnot_pd(a, b)
        }
        fn cmp_lt(a: V, b: V) -> M {
            _mm512_cmp_pd_mask::<_CMP_LT_OQ>(a, b)
        }
        fn cmp_le(a: V, b: V) -> M {
            _mm512_cmp_pd_mask::<_CMP_LE_OQ>(a, b)
        }
        fn cmp_eq(a: V, b: V) -> M {
            _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(a, b)
        }
        /// Not equal, or unordered (as `!=`).
        fn cmp_ne(a: V, b: V) -> M {
            _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(a, b)
        }
        /// Not `a <= b` (NaN included).
        fn cmp_nle(a: V, b: V) -> M {
            _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(a, b)
        }
        fn cmp_unord(a: V, b: V) -> M {
            _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(a, b)
        }
        /// `a` where `m`, else `b`.
        fn sel(m: M, a: V, b: V) -> V {
            _mm512_mask_blend_pd(m, b, a)
        }
        fn mor(a: M, b: M) -> M {
            a | b
        }
        fn mand(a: M, b: M) -> M {
            a & b
        }
        fn any(m: M) -> bool {
            m != 0
        }
        fn flag(m: M) -> V {
            _mm512_maskz_mov_pd(m, _mm512_set1_pd(1.0))
        }
        /// Where the sign bit of `x` is set.
        fn sign_set(x: V) -> M {
            _mm512_cmplt_epi64_mask(_mm512_castpd_si512(x), _mm512_setzero_si512())
        }
        /// From `x * 2/pi + 1.5 * 2^52`: (q odd, sin's sign bit, cos's sign bit).
        fn quadrant(shifted: V) -> (M, V, V) {
            let q = _mm512_castpd_si512(shifted);
            let one = _mm512_set1_epi64(1);
            let odd = _mm512_cmpeq_epi64_mask(_mm512_and_si512(q, one), one);
            let s = _mm512_slli_epi64::<63>(_mm512_srli_epi64::<1>(q));
            let c = _mm512_slli_epi64::<63>(_mm512_srli_epi64::<1>(_mm512_add_epi64(q, one)));
            (odd, _mm512_castsi512_pd(s), _mm512_castsi512_pd(c))
        }
    }
}
