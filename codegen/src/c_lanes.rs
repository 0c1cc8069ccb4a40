//! The lanes form of the C batch entry points: the straight-line body of a kernel run on
//! several items at once in GCC/Clang vector-extension types (8, 4 or 2 lanes, see
//! [`WIDTHS`]), the items transposed in blocks (array of structures to lanes and back).
//!
//! Every operation keeps the single call's semantics lane by lane, so a batch item equals
//! the single call: `+ - * /`, negation, comparisons, `fabs`, `fmax`/`fmin` (NaN operands
//! as C's), the bit-mask select and `sqrt` (one instruction on x86) are vector operations;
//! in double precision `sin`, `cos` and `atan2` are the kernel's own vector functions
//! (within 2 ulps of the C library's); `exp`, `log`, and `sin`, `cos`, `atan2` in single
//! precision call the C library once per lane (they are a few of the thousands of
//! operations of a kernel). Each `P_DISPATCH` copy lowers the vectors to its widest
//! registers: one AVX-512 register per value, two AVX2 or four SSE2 ones.
//!
//! With runtime axes or parameters (shared by all items), the operations that read only
//! them and constants ([`Kernel::hoist`]) run once per batch call, in `P_*_shared<W>`
//! (the same vector code, so the same values), and the items' lanes read the values they
//! need from a `hoisted` buffer on the stack: for the paper arm's IK, 503 of the 1185
//! operations per item at order 0.

use crate::abi::{c_scalar, AbiParam, Role, Signature};
use crate::c::{doubles_read, literal};
use crate::ir::{c_f32, fill, Id, Node, Spelling};
use crate::moves::{BlockMoves, Group};
use crate::sym::{Hoist, Kernel, Param, ScalarType, Store};
use crate::writer::Writer;

/// Whether `kernel` has a lanes form: its outputs are of its own real type or status words,
/// and it reads arrays only.
pub(crate) fn has_lanes(kernel: &Kernel) -> bool {
    kernel.params().iter().all(|p| match p {
        Param::InputArray { .. } => true,
        Param::InputScalar { .. } => false,
        Param::Output { ty, .. } => *ty == kernel.real() || *ty == ScalarType::U32,
    })
}

/// The `P_LANES` switch and the `P_TARGET_V4` / `P_TARGET_V3` attributes of the widths.
pub(crate) fn lanes_macro(up: &str) -> Vec<String> {
    let l = format!("{up}_LANES");
    let mut lines = vec![
        format!("/* {l}: the batch entry points run the body on several items at once in GCC/Clang vector"),
        " * types, the items transposed in blocks: on x86-64, 8 lanes compiled for x86-64-v4 (AVX-512) when".into(),
        " * the CPU has it (checked on each call, __builtin_cpu_supports), else 4 lanes for x86-64-v3 (AVX2".into(),
        format!(" * + FMA), else 2 (SSE2); elsewhere 2 lanes (NEON). Define {up}_NO_LANES (or {l} as 0) for a loop"),
        " * over the single call. Either way item i equals the single call on it to a few ulps (the vector".into(),
        " * sin, cos and atan2 are the kernel's own, within 2 ulps of glibc's; status words identical".into(),
        " * except where a rounding difference crosses a threshold). */".into(),
        format!("#ifndef {l}"),
        format!("#if !defined({up}_NO_LANES) && !defined(__CUDACC__) && \\"),
        "    (defined(__clang__) || (defined(__GNUC__) && __GNUC__ >= 9))".into(),
        format!("#define {l} 1"),
        "#else".into(),
        format!("#define {l} 0"),
        "#endif".into(),
        "#endif".into(),
        format!("#ifndef {up}_LANES_X86"),
        format!("#if {l} && defined(__x86_64__) && !defined({up}_NO_DISPATCH) && \\"),
        "    ((defined(__clang__) && __clang_major__ >= 14) || (!defined(__clang__) && __GNUC__ >= 12))".into(),
        format!("#define {up}_LANES_X86 1"),
        "#else".into(),
        format!("#define {up}_LANES_X86 0"),
        "#endif".into(),
        "#endif".into(),
        format!("/* {up}_LANES_WIDTH: 8, 4 or 2 caps the width on x86-64 (tests, timing): the batch uses that"),
        " * width where the CPU runs it (8: AVX-512, 4: AVX2 and FMA), else the CPU's widest below it;".into(),
        " * 0, the default, the CPU's widest. A constant cap of 4 or 2 also leaves the wider lanes out".into(),
        format!(" * of the build ({up}_LANES_8, {up}_LANES_4): less code, compiled faster; a cap read at run time"),
        " * (an expression the preprocessor cannot evaluate) keeps every width. */".into(),
        format!("#ifndef {up}_LANES_WIDTH"),
        format!("#define {up}_LANES_WIDTH 0"),
        "#endif".into(),
    ];
    // P_LANES_8, P_LANES_4: whether the x86 widths are in the build.
    for (width, _) in WIDTHS.iter().filter(|(_, t)| !t.is_empty()) {
        lines.extend([
            format!("#if {up}_LANES_X86 && ({up}_LANES_WIDTH == 0 || {up}_LANES_WIDTH >= {width})"),
            format!("#define {up}_LANES_{width} 1"),
            "#else".into(),
            format!("#define {up}_LANES_{width} 0"),
            "#endif".into(),
        ]);
    }
    lines.extend([
        format!("#if {up}_LANES_X86"),
        format!("#define {up}_TARGET_V4 __attribute__((target(\"avx512f,avx512dq,avx512vl,avx512bw,avx2,fma\")))"),
        format!("#define {up}_TARGET_V3 __attribute__((target(\"avx2,fma\")))"),
        "#else".into(),
        format!("#define {up}_TARGET_V4"),
        format!("#define {up}_TARGET_V3"),
        "#endif".into(),
    ]);
    lines
}

/// The widths written (lanes per vector) and the instruction set each is compiled for:
/// `P_TARGET_V4` (AVX-512) for 8, `P_TARGET_V3` (AVX2 + FMA) for 4, the baseline for 2.
pub(crate) const WIDTHS: [(usize, &str); 3] = [(8, "TARGET_V4"), (4, "TARGET_V3"), (2, "")];

/// The target attribute macro of a width (`P_TARGET_V4`), or nothing for the baseline.
/// Every function of a width carries it: GCC lowers vector operations per function, before
/// inlining, so an inlined helper without it would be lowered for the baseline.
fn target_attr(up: &str, width: usize) -> String {
    WIDTHS
        .iter()
        .find(|(w, _)| *w == width)
        .filter(|(_, t)| !t.is_empty())
        .map_or(String::new(), |(_, t)| format!("{up}_{t}"))
}

/// The name prefix of width `width`'s types and helpers (`P8` for `P_`).
pub(crate) fn width_prefix(up: &str, width: usize) -> String {
    format!("{up}{width}")
}

/// The vector types and helpers of one width, written once per header inside `#if P_LANES`.
pub(crate) fn write_helpers(w: &mut Writer, up: &str, real: ScalarType, width: usize) {
    let f32 = real == ScalarType::F32;
    let (s, m, bytes) = if f32 {
        ("float", "int32_t", 4 * width)
    } else {
        ("double", "int64_t", 8 * width)
    };
    let wp = width_prefix(up, width);
    let (v, mk) = (format!("{wp}_v"), format!("{wp}_m"));
    w.line(&format!(
        "/* {width} lanes of {s} and their masks (-1 true, 0 false; flags 1 or 0). */"
    ));
    w.line(&format!(
        "typedef {s} {v} __attribute__((vector_size({bytes})));"
    ));
    w.line(&format!(
        "typedef {m} {mk} __attribute__((vector_size({bytes})));"
    ));
    // Macros, not functions: no vector crosses a call (GCC warns, -Wpsabi, that passing
    // 64-byte vectors by value depends on the instruction set), and operands are pure.
    let all = vec!["(x)"; width].join(", ");
    // C's compound literal; C++ (which forbids those) initializes by braces.
    w.line("#ifdef __cplusplus");
    w.line(&format!("#define {wp}_vsplat(x) ({v}{{{all}}})"));
    w.line(&format!("#define {wp}_vlist(...) ({v}{{ __VA_ARGS__ }})"));
    w.line(&format!("#define {wp}_msplat(x) ({mk}{{{all}}})"));
    w.line("#else");
    w.line(&format!("#define {wp}_vsplat(x) (({v}){{{all}}})"));
    w.line(&format!("#define {wp}_vlist(...) (({v}){{ __VA_ARGS__ }})"));
    w.line(&format!("#define {wp}_msplat(x) (({mk}){{{all}}})"));
    w.line("#endif");
    w.line(&format!(
        "#define {wp}_vsel(c, a, b) (({v})((({mk})(a) & (c)) | (({mk})(b) & ~(c))))"
    ));
    w.line(&format!(
        "#define {wp}_vabs(a) (({v})(({mk})(a) & ~({mk}){wp}_vsplat(-0.0{})))",
        if f32 { "F" } else { "" }
    ));
    write_sqrt(w, up, &wp, real, width);
    if !f32 {
        // Whether any lane of a mask is set: one test instead of a branch per lane (the
        // sin/cos fallback for huge arguments; order 0: 6 % of the 8-lane batch).
        let lanes: Vec<String> = (0..width).map(|l| format!("(m)[{l}]")).collect();
        let generic = format!("#define {wp}_vany(m) ({})", lanes.join(" | "));
        let x86 = match width {
            8 => Some(format!(
                "#define {wp}_vany(m) _mm512_test_epi64_mask((__m512i)(m), (__m512i)(m))"
            )),
            4 => Some(format!(
                "#define {wp}_vany(m) _mm256_movemask_pd((__m256d)(m))"
            )),
            2 => Some(format!(
                "#define {wp}_vany(m) _mm_movemask_pd((__m128d)(m))"
            )),
            _ => None,
        };
        x86_or_generic(w, up, x86.map(|l| vec![l]), &[generic]);
        let text = VECTOR_MATH_F64
            .replace("W_N", &width.to_string())
            .replace("W_TARGET", &target_attr(up, width))
            .replace("W_", &format!("{wp}_"))
            .replace("P_", &format!("{up}_"));
        for line in text.lines() {
            w.line(line);
        }
    }
    // C's fmax/fmin: a NaN operand yields the other one. The x86 widths use the max/min
    // instructions (b > a ? b : a, the second operand where unordered), b where a is NaN
    // (AVX-512: the masked max keeps b there; AVX2: a blend): 2-3 instructions instead of
    // 2 compares, 2 mask conversions and 2 selects (the status bound's 157 maxima were a
    // fifth of the 8-lane order-3 body). Not _mm512_max_pd: GCC 12's C++ mode warns
    // (-Wuninitialized) on its `_mm512_undefined_pd()`.
    let generic = |op: &str, f: &str| {
        format!(
            "#define {wp}_v{f}(a, b) {wp}_vsel(({mk})((a) != (a)), (b), {wp}_vsel(({mk})((b) {op} (a)), (b), (a)))"
        )
    };
    let x86 = |f: &str| {
        match (f32, width) {
        (false, 8) => Some(format!(
            "#define {wp}_v{f}(a, b) (({v})_mm512_mask_{f}_pd((__m512d)(b), _mm512_cmp_pd_mask((__m512d)(a), (__m512d)(a), _CMP_ORD_Q), (__m512d)(b), (__m512d)(a)))"
        )),
        (false, 4) => Some(format!(
            "#define {wp}_v{f}(a, b) (({v})_mm256_blendv_pd(_mm256_{f}_pd((__m256d)(b), (__m256d)(a)), (__m256d)(b), _mm256_cmp_pd((__m256d)(a), (__m256d)(a), _CMP_UNORD_Q)))"
        )),
        _ => None,
    }
    };
    // Where `a` is never NaN (Graph::never_nan: the status bound's maxima), the max/min
    // alone: `b > a ? b : a` keeps `a` where unordered, fmax's result then.
    let generic_ord = |op: &str, f: &str| {
        format!("#define {wp}_v{f}_ord(a, b) {wp}_vsel(({mk})((b) {op} (a)), (b), (a))")
    };
    let x86_ord = |f: &str| {
        match (f32, width) {
        // The masked form with every lane set (one vmaxpd): see above for why not the
        // plain intrinsic.
        (false, 8) => Some(format!(
            "#define {wp}_v{f}_ord(a, b) (({v})_mm512_mask_{f}_pd((__m512d)(b), (__mmask8)0xFF, (__m512d)(b), (__m512d)(a)))"
        )),
        (false, 4) => Some(format!(
            "#define {wp}_v{f}_ord(a, b) (({v})_mm256_{f}_pd((__m256d)(b), (__m256d)(a)))"
        )),
        _ => None,
    }
    };
    if has_transpose(real, width) {
        write_row_type(w, up, &wp, width);
    }
    let x86 = [x86("max"), x86("min"), x86_ord("max"), x86_ord("min")]
        .into_iter()
        .collect::<Option<Vec<_>>>();
    let generic = [
        generic(">", "max"),
        generic("<", "min"),
        generic_ord(">", "max"),
        generic_ord("<", "min"),
    ];
    x86_or_generic(w, up, x86, &generic);
    w.blank();
}

/// `{wp}_vsqrt(out, a)`: the square root of every lane. On x86 one `sqrtpd`/`sqrtps`
/// (the same correctly rounded value as the C library's `sqrt`, without its `errno`), which
/// the C library called once per lane before: at order 0 that loop was a fifth of the
/// 8-lane batch's time (52 against 40 ns per target on Zen 4). Elsewhere, and for 2 lanes
/// of `float`, the library per lane.
fn write_sqrt(w: &mut Writer, up: &str, wp: &str, real: ScalarType, width: usize) {
    let v = format!("{wp}_v");
    let f32 = real == ScalarType::F32;
    let x86 = match (f32, width) {
        // Not _mm512_sqrt_pd: GCC 12's C++ mode warns (-Wuninitialized) on its
        // `_mm512_undefined_pd()`; the all-lanes masked form is the same instruction.
        (false, 8) => Some("_mm512_mask_sqrt_pd((__m512d)*a, (__mmask8)0xFF, (__m512d)*a)"),
        (false, 4) => Some("_mm256_sqrt_pd((__m256d)*a)"),
        (false, 2) => Some("_mm_sqrt_pd((__m128d)*a)"),
        (true, 8) => Some("_mm256_sqrt_ps((__m256)*a)"),
        (true, 4) => Some("_mm_sqrt_ps((__m128)*a)"),
        _ => None,
    };
    w.blank();
    w.line(&format!(
        "static inline {up}_ALWAYS_INLINE {} void {wp}_vsqrt({v} *out, const {v} *a)",
        target_attr(up, width)
    ));
    w.line("{");
    let lanewise = [
        "    int l;".to_string(),
        format!("    {v} r;"),
        format!(
            "    for (l = 0; l < {width}; ++l) r[l] = {}((*a)[l]);",
            if f32 { "sqrtf" } else { "sqrt" }
        ),
        "    *out = r;".to_string(),
    ];
    let x86 = x86.map(|e| vec![format!("    *out = ({v}){e};")]);
    x86_or_generic(w, up, x86, &lanewise);
    w.line("}");
    w.blank();
}

/// `x86` under `#if P_LANES_X86`, else `generic`; `generic` alone where a width has no
/// x86 form.
fn x86_or_generic(w: &mut Writer, up: &str, x86: Option<Vec<String>>, generic: &[String]) {
    match x86 {
        Some(x86) => {
            w.line(&format!("#if {up}_LANES_X86"));
            x86.iter().for_each(|l| w.line(l));
            w.line("#else");
            generic.iter().for_each(|l| w.line(l));
            w.line("#endif");
        }
        None => generic.iter().for_each(|l| w.line(l)),
    }
}

/// Whether blocks of `width` lanes of `real` buffers are transposed by shuffles
/// ([`transpose_stmts`]): f64 in the 8- and 4-lane x86 widths.
fn has_transpose(real: ScalarType, width: usize) -> bool {
    real == ScalarType::F64 && (width == 8 || width == 4)
}

/// `{wp}_u`: an unaligned, aliasing vector to load and store the items' rows with, in
/// the widths whose blocks are transposed by shuffles ([`has_transpose`]).
fn write_row_type(w: &mut Writer, up: &str, wp: &str, width: usize) {
    w.line(&format!("#if {up}_LANES_X86"));
    w.line(&format!(
        "typedef double {wp}_u __attribute__((vector_size({}), aligned(8), may_alias));",
        8 * width
    ));
    w.line("#endif");
}

/// The statements transposing a `width` x `width` block: `rows` (row i: `width`
/// consecutive values of item i) into vectors (vector j: value j of every item), or back
/// (the same shuffles), in log2(width) rounds of two-input shuffles
/// (`__builtin_shufflevector`: GCC 12 and Clang, which `P_LANES_X86` requires), the
/// temporaries named from `prefix`; returns the statements and the names of the
/// transposed vectors. Shuffles replace element-by-element moves through memory, which
/// were about a third of the 8-lane order-3 batch's instructions.
fn transpose_stmts(
    v: &str,
    width: usize,
    rows: &[String],
    prefix: &str,
) -> (Vec<String>, Vec<String>) {
    let sh = |a: &str, b: &str, idx: &[usize]| {
        let i: Vec<String> = idx.iter().map(|x| x.to_string()).collect();
        format!("__builtin_shufflevector({a}, {b}, {})", i.join(", "))
    };
    let mut stmts = Vec::new();
    // Round s pairs vectors 2^s apart: interleaving blocks of 2^s values.
    let mut cur: Vec<String> = rows.to_vec();
    let mut round = 0;
    let mut blk = 1;
    while blk < width {
        let mut next = vec![String::new(); width];
        for i in 0..width {
            if i & blk != 0 {
                continue;
            }
            let (a, b) = (&cur[i], &cur[i + blk]);
            // lo: blocks 0, 2, 4.. of a and b interleaved; hi: blocks 1, 3, 5..
            let pick = |odd: usize| -> Vec<usize> {
                let mut idx = Vec::with_capacity(width);
                let mut base = 0;
                while base < width {
                    for k in 0..blk {
                        idx.push(base + odd * blk + k);
                    }
                    for k in 0..blk {
                        idx.push(width + base + odd * blk + k);
                    }
                    base += 2 * blk;
                }
                idx
            };
            let (lo, hi) = (
                format!("{prefix}s{round}_{i}"),
                format!("{prefix}s{round}_{}", i + blk),
            );
            stmts.push(format!("const {v} {lo} = {};", sh(a, b, &pick(0))));
            stmts.push(format!("const {v} {hi} = {};", sh(a, b, &pick(1))));
            next[i] = lo;
            next[i + blk] = hi;
        }
        cur = next;
        round += 1;
        blk *= 2;
    }
    // After the rounds, position j holds value j of every row.
    (stmts, cur)
}

/// The vector spelling of an operation, `$i` the operands (vectors).
fn vector_spelling(node: &Node, wp: &str, f32: bool) -> Option<String> {
    Some(match node {
        Node::Add(..) => "$0 + $1".into(),
        Node::Sub(..) => "$0 - $1".into(),
        Node::Mul(..) => "$0 * $1".into(),
        Node::Div(..) => "$0 / $1".into(),
        Node::Neg(..) => "-$0".into(),
        Node::Sqrt(..) => format!("CALL {wp}_vsqrt(&T, &a0)"),
        // Per lane (`LANEWISE`: the caller writes a loop over the lanes).
        Node::Sin(..) if !f32 => format!("CALL {wp}_vsincos(&T, &unused, &a0)"),
        Node::Cos(..) if !f32 => format!("CALL {wp}_vsincos(&unused, &T, &a0)"),
        Node::Atan2(..) if !f32 => format!("CALL {wp}_vatan2(&T, &a0, &a1)"),
        Node::Sin(..) => "LANEWISE sin($0[l])".into(),
        Node::Cos(..) => "LANEWISE cos($0[l])".into(),
        Node::Atan2(..) => "LANEWISE atan2($0[l], $1[l])".into(),
        Node::Exp(..) => "LANEWISE exp($0[l])".into(),
        Node::Ln(..) => "LANEWISE log($0[l])".into(),
        Node::Abs(..) => format!("{wp}_vabs($0)"),
        Node::Max(..) => format!("{wp}_vmax($0, $1)"),
        Node::Min(..) => format!("{wp}_vmin($0, $1)"),
        // Comparisons give -1 (true) or 0 in the mask type; negated: the flag, 1 or 0.
        Node::Lt(..) => format!("-({wp}_m)($0 < $1)"),
        Node::Le(..) => format!("-({wp}_m)($0 <= $1)"),
        Node::Select(..) => format!("{wp}_vsel(({wp}_m)($0 != {wp}_vsplat(0)), $1, $2)"),
        // The scalar spelling's bound, in the kernel's precision (BOUND set by the caller).
        Node::Finite(..) => format!("-({wp}_m)({wp}_vabs($0) <= {wp}_vsplat(BOUND))"),
        Node::Const(_) | Node::Input(_) => return None,
    })
}

/// Branch-free vector `sin`, `cos` and `atan2` in double precision (`P_` stands for the
/// prefix): fdlibm's kernels on a three-part Cody-Waite reduction by pi/2, exact for
/// |x| < 2^20 pi/2 (other lanes, and NaN or infinite ones, call libm), and Cephes'
/// rational `atan` (|t| <= 0.66, else pi/4 + atan((t - 1) / (t + 1))) with the quadrant fixed by
/// masks. Accuracy against glibc: `codegen/tests/c_lanes_math.rs`.
const VECTOR_MATH_F64: &str = r#"static inline P_ALWAYS_INLINE W_TARGET void W_vsincos(W_v *s, W_v *c, const W_v *xp)
{
    const W_v x = *xp;
    const W_v shift = W_vsplat(6755399441055744.0);
    const W_v kd = (x * W_vsplat(6.36619772367581382433e-01) + shift) - shift;
    const W_v r = ((x - kd * W_vsplat(1.57079632673412561417e+00)) - kd * W_vsplat(6.07710050630396597660e-11)) - kd * W_vsplat(2.02226624871116645580e-21);
    const W_v z = r * r;
    const W_v ps = W_vsplat(8.33333333332248946124e-03) + z * (W_vsplat(-1.98412698298579493134e-04) + z * (W_vsplat(2.75573137070700676789e-06) + z * (W_vsplat(-2.50507602534068634195e-08) + z * W_vsplat(1.58969099521155010221e-10))));
    const W_v sr = r + (z * r) * (W_vsplat(-1.66666666666666324348e-01) + z * ps);
    const W_v pc = z * (W_vsplat(4.16666666666666019037e-02) + z * (W_vsplat(-1.38888888888741095749e-03) + z * (W_vsplat(2.48015872894767294178e-05) + z * (W_vsplat(-2.75573143513906633035e-07) + z * (W_vsplat(2.08757232129817482790e-09) + z * W_vsplat(-1.13596475577881948265e-11))))));
    const W_v hz = W_vsplat(0.5) * z;
    const W_v w = W_vsplat(1.0) - hz;
    const W_v cr = w + (((W_vsplat(1.0) - w) - hz) + z * pc);
    const W_m q = __builtin_convertvector(kd, W_m);
    const W_m one = W_msplat(1);
    const W_m odd = -(q & one);
    const W_m sign_bit = (W_m)W_vsplat(-0.0);
    const W_m s_neg = -((q >> one) & one) & sign_bit;
    const W_m c_neg = -(((q + one) >> one) & one) & sign_bit;
    W_v so = (W_v)((W_m)W_vsel(odd, cr, sr) ^ s_neg);
    so = W_vsel((W_m)(x == W_vsplat(0.0)), x, so); /* sin(-0) = -0 */
    W_v co = (W_v)((W_m)W_vsel(odd, sr, cr) ^ c_neg);
    const W_m big = ~(W_m)(W_vabs(x) <= W_vsplat(1647099.0));
    if (W_vany(big)) {
        int l;
        for (l = 0; l < W_N; ++l) {
            if (big[l]) {
                so[l] = sin(x[l]);
                co[l] = cos(x[l]);
            }
        }
    }
    *s = so;
    *c = co;
}

static inline P_ALWAYS_INLINE W_TARGET void W_vatan2(W_v *out, const W_v *yp, const W_v *xp)
{
    const W_v y = *yp, x = *xp;
    const W_v ax = W_vabs(x), ay = W_vabs(y);
    const W_m swap = (W_m)(ay > ax);
    const W_v num = W_vsel(swap, ax, ay), den = W_vsel(swap, ay, ax);
    /* 0/0 -> 0 (atan2 of zeros), inf/inf -> 1 (pi/4). */
    W_v t = num / den;
    t = W_vsel((W_m)(den == W_vsplat(0.0)), W_vsplat(0.0), t);
    t = W_vsel((W_m)(num == W_vsplat(HUGE_VAL)), W_vsplat(1.0), t);
    /* t in [0, 1]: above tan(pi/8), atan(t) = pi/4 + atan((t - 1) / (t + 1)). */
    const W_m hi = (W_m)(t > W_vsplat(0.66));
    const W_v u = W_vsel(hi, (t - W_vsplat(1.0)) / (t + W_vsplat(1.0)), t);
    const W_v z = u * u;
    const W_v pn = (((W_vsplat(-8.750608600031904122785e-01) * z + W_vsplat(-1.615753718733365076637e+01)) * z + W_vsplat(-7.500855792314704667340e+01)) * z + W_vsplat(-1.228866684490136173410e+02)) * z + W_vsplat(-6.485021904942025371773e+01);
    const W_v pd = ((((z + W_vsplat(2.485846490142306297962e+01)) * z + W_vsplat(1.650270098316988542046e+02)) * z + W_vsplat(4.328810604912902668951e+02)) * z + W_vsplat(4.853903996359136964868e+02)) * z + W_vsplat(1.945506571482613964425e+02);
    const W_v at = u + u * (z * pn / pd);
    W_v a = W_vsel(hi, W_vsplat(7.85398163397448278999e-01) + (at + W_vsplat(3.061616997868382943065e-17)), at);
    /* Undo the swap, then the quadrant of x, then the sign of y. */
    a = W_vsel(swap, (W_vsplat(1.57079632679489655800e+00) - a) + W_vsplat(6.123233995736765886130e-17), a);
    const W_m xneg = (W_m)(x < W_vsplat(0.0)) | ((W_m)(x == W_vsplat(0.0)) & ((W_m)x >> W_msplat(63)));
    a = W_vsel(xneg, (W_vsplat(3.14159265358979311600e+00) - a) + W_vsplat(1.224646799147353177226e-16), a);
    a = (W_v)((W_m)a | ((W_m)y & (W_m)W_vsplat(-0.0)));
    /* NaN in, NaN out. */
    *out = W_vsel((W_m)((x != x) | (y != y)), x + y, a);
}
"#;

/// Which part of a batch kernel a lanes function computes (see [`Kernel::hoist`]).
#[derive(Clone, Copy)]
pub(crate) enum LanesPart<'a> {
    /// The operations of one item: reads the hoisted values from `hoisted` (when there
    /// are any), writes the outputs.
    Items(&'a Hoist),
    /// The operations on the shared inputs alone, once per call: writes `hoisted` (lane
    /// 0 of each value, all lanes being equal).
    Shared(&'a Hoist),
}

/// The name of the buffer of hoisted values in the lanes and block functions.
pub(crate) const HOISTED: &str = "hoisted";

/// Writes `name(...)`: the body of `kernel` on vectors, or the part of it `part` names.
/// The items part takes the batch call's buffers at `width` items (`targets` of `width`
/// items in the single-call layout back to back; shared ones, the runtime axes, as they
/// are) and moves them into lanes and back in the body ([`BlockMoves`]); the shared
/// part takes the shared buffers and writes `hoisted`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_lanes_fn(
    w: &mut Writer,
    kernel: &Kernel,
    sig: &Signature,
    name: &str,
    up: &str,
    (func, restrict): (&str, &str),
    width: usize,
    part: LanesPart,
) {
    let g = kernel.graph();
    let real = kernel.real();
    let f32 = real == ScalarType::F32;
    let wp = width_prefix(up, width);
    let (v, mk) = (format!("{wp}_v"), format!("{wp}_m"));
    let scalar = c_scalar(real);
    let bound = if f32 {
        "3.40282347e+38F"
    } else {
        "1.7976931348623157e308"
    };
    let shared = sig.shared_names();
    let (hoist, items) = match part {
        LanesPart::Items(h) => (h, true),
        LanesPart::Shared(h) => (h, false),
    };
    let mut params: Vec<String> = if items {
        sig.params()
            .iter()
            .map(|p| p.c_batch_param(restrict))
            .collect()
    } else {
        kernel
            .params()
            .iter()
            .filter(|p| shared.contains(&p.name()))
            .map(|p| format!("const {scalar} *{}", p.name()))
            .collect()
    };
    if !hoist.values.is_empty() {
        let c = if items { "const " } else { "" };
        params.push(format!("{c}{scalar} *{HOISTED}"));
    }
    // Both parts are called from the batch entry point, compiled for the baseline (GCC
    // does not inline across instruction sets), the items part also from the block of
    // the last items: not inlined there (one copy of the body).
    let inline = if items {
        "__attribute__((noinline)) "
    } else {
        ""
    };
    w.line(&format!(
        "{func} static {inline}{} void {name}({})",
        target_attr(up, width),
        params.join(", ")
    ));
    w.line("{");
    w.push_indent(4);
    w.line("int l;");
    w.line("(void)l;");
    // Parameters the part may not read (the items part its shared ones, the shared part
    // those that the items read only as operands): no warning.
    if items {
        for p in sig.params() {
            w.line(&format!("(void){};", p.batch_name()));
        }
    } else {
        for p in shared.iter() {
            w.line(&format!("(void){p};"));
        }
    }
    let temps = kernel.temp_numbers();
    let operand = |id: Id| -> String {
        match g.node(id) {
            Node::Const(b) => format!("{wp}_vsplat({})", literal(f64::from_bits(b), real)),
            Node::Input(n) => {
                let inp = &g.inputs()[n as usize];
                if shared.contains(&inp.array.as_str()) {
                    format!("{wp}_vsplat({inp})")
                } else {
                    input_name(&inp.array, inp.index.unwrap_or(0))
                }
            }
            _ => match hoist.slot(id) {
                Some(k) if items => format!("{wp}_vsplat({HOISTED}[{k}])"),
                _ => format!("t{}", temps[id.index()]),
            },
        }
    };
    let as_double = doubles_read(kernel);
    let never_nan = g.never_nan();
    let mut moves = BlockMoves::new(kernel, sig, hoist, width, has_transpose(real, width));
    let value = |p: &AbiParam, s: &Store| -> String {
        match s {
            Store::Value(x) if p.scalar() == ScalarType::U32 => {
                format!("__builtin_convertvector({}, {mk})", operand(*x))
            }
            Store::Value(x) => operand(*x),
            Store::Word(word) => word.render(
                |f| format!("c{}", temps[f.index()]),
                |n| format!("{wp}_msplat({n})"),
            ),
        }
    };
    let load = |w: &mut Writer, grp: Group| {
        for line in load_group(sig, grp, &wp, width) {
            w.line(&line);
        }
    };
    // An output group: its input operands loaded first (an output may be an input).
    let store = |w: &mut Writer, moves: &mut BlockMoves, grp: Group| {
        let p = &sig.params()[grp.param];
        let (elements, due) = moves.output(g, grp, width);
        for due in due {
            load(w, due);
        }
        let values: Vec<String> = elements.iter().map(|s| value(p, s)).collect();
        for line in store_group(p, grp, &values, &wp, width) {
            w.line(&line);
        }
    };
    for &id in &kernel.schedule() {
        if hoist.once[id.index()] == items {
            continue;
        }
        let node = g.node(id);
        let (Some(info), Some(spelling)) = (node.info(), vector_spelling(&node, &wp, f32)) else {
            continue;
        };
        if items {
            for grp in moves.loads(g, node.args().collect::<Vec<_>>()) {
                load(w, grp);
            }
        }
        let t = temps[id.index()];
        let mut ops: Vec<String> = node.args().map(operand).collect();
        // A max/min with an operand that is never NaN: that one first, no NaN test.
        let spelling = match g.ordered_first(&never_nan, id) {
            Some((a, b)) => {
                ops = vec![operand(a), operand(b)];
                let f = node.head().expect("an operation");
                format!("{wp}_v{f}_ord($0, $1)")
            }
            None => spelling,
        };
        let expr = fill(&spelling.replace("BOUND", bound), &ops);
        let expr = if f32 { c_f32(&expr) } else { expr };
        match info.c {
            Spelling::Flag(_) => {
                w.line(&format!("const {mk} c{t} = {expr};"));
                if as_double[id.index()] {
                    // The flag as 1.0 or 0.0: the compare's mask (all ones or zeros) and
                    // the bits of 1.0, one `and` (converting the integer is no single
                    // instruction before AVX-512: GCC made 12 per flag on 4 lanes).
                    w.line(&format!(
                        "const {v} t{t} = ({v})(-c{t} & ({mk}){wp}_vsplat(1));"
                    ));
                }
            }
            Spelling::Value(_) | Spelling::Select => {
                if let Some(call) = spelling.strip_prefix("CALL ") {
                    // Operands copied into locals, whose addresses the helper takes.
                    let locals: Vec<String> = ops
                        .iter()
                        .enumerate()
                        .map(|(i, o)| format!("const {v} a{i} = {o};"))
                        .collect();
                    w.line(&format!("{v} t{t};"));
                    w.line(&format!(
                        "{{ {v} unused; {} {}; (void)unused; }}",
                        locals.join(" "),
                        call.replace("&T", &format!("&t{t}"))
                    ));
                } else if let Some(call) = expr.strip_prefix("LANEWISE ") {
                    w.line(&format!("{v} t{t};"));
                    w.line(&format!("for (l = 0; l < {width}; ++l) t{t}[l] = {call};"));
                } else {
                    w.line(&format!("const {v} t{t} = {expr};"));
                }
            }
        }
        if items {
            for grp in moves.stores_after(id) {
                store(w, &mut moves, grp);
            }
        }
    }
    if !items {
        for (k, &id) in hoist.values.iter().enumerate() {
            w.line(&format!("{HOISTED}[{k}] = t{}[0];", temps[id.index()]));
        }
        w.pop_indent();
        w.line("}");
        return;
    }
    for grp in moves.rest(sig) {
        store(w, &mut moves, grp);
    }
    w.pop_indent();
    w.line("}");
}

/// The name of input element `e` of array `array` in a lanes body.
fn input_name(array: &str, e: usize) -> String {
    format!("in_{array}_{e}")
}

/// The statements loading input group `grp` of a lanes body from its batch buffer (rows
/// of `width` items): a block by one row load per item and a transposition, an element
/// lane by lane.
fn load_group(sig: &Signature, grp: Group, wp: &str, width: usize) -> Vec<String> {
    let p = &sig.params()[grp.param];
    let (v, batch, len, e) = (format!("{wp}_v"), p.batch_name(), p.len(), grp.first);
    if !grp.block {
        let lanes: Vec<String> = (0..width)
            .map(|l| format!("{batch}[{}]", l * len + e))
            .collect();
        return vec![format!(
            "const {v} {} = {wp}_vlist({});",
            input_name(p.name(), e),
            lanes.join(", ")
        )];
    }
    let rows: Vec<String> = (0..width).map(|l| format!("{batch}{e}_r{l}")).collect();
    let mut out: Vec<String> = rows
        .iter()
        .enumerate()
        .map(|(l, r)| {
            format!(
                "const {v} {r} = ({v})*(const {wp}_u *)({batch} + {});",
                l * len + e
            )
        })
        .collect();
    let (stmts, cols) = transpose_stmts(&v, width, &rows, &format!("{batch}{e}_"));
    out.extend(stmts);
    // (A kernel need not read every element of a block: `(void)`, no warning.)
    out.extend(cols.iter().enumerate().map(|(j, c)| {
        let x = input_name(p.name(), e + j);
        format!("const {v} {x} = {c}; (void){x};")
    }));
    out
}

/// The statements storing output group `grp` of a lanes body, of `values` (vector
/// expressions, one per element), to its batch buffer (rows of `width` items): a block by
/// a transposition and one row store per item, an element lane by lane.
fn store_group(p: &AbiParam, grp: Group, values: &[String], wp: &str, width: usize) -> Vec<String> {
    let (v, batch, len, e) = (format!("{wp}_v"), p.batch_name(), p.len(), grp.first);
    if !grp.block {
        let (ty, cast) = if p.scalar() == ScalarType::U32 {
            (format!("{wp}_m"), "(uint32_t)")
        } else {
            (v, "")
        };
        return vec![format!(
            "{{ const {ty} x = {}; for (l = 0; l < {width}; ++l) {batch}[l * {len} + {e}] = {cast}x[l]; }}",
            values[0]
        )];
    }
    // The block's values as named vectors (the shuffles take names).
    let rows: Vec<String> = (0..width).map(|j| format!("{batch}{e}_v{j}")).collect();
    let mut out: Vec<String> = rows
        .iter()
        .zip(values)
        .map(|(r, x)| format!("const {v} {r} = {x};"))
        .collect();
    let (stmts, items) = transpose_stmts(&v, width, &rows, &format!("{batch}{e}_"));
    out.extend(stmts);
    out.extend(
        items
            .iter()
            .enumerate()
            .map(|(l, x)| format!("*({wp}_u *)({batch} + {}) = {x};", l * len + e)),
    );
    out
}

/// Writes the block function `{base}_block{width}(...)`, for the last `m` items of a
/// batch (1 to `width - 1`): the items copied into `width` items on the stack (the last one
/// repeated), `{base}_lanes{width}` run on them, the first `m` results copied back. (Whole
/// blocks of `width` items go to `{base}_lanes{width}` directly.) With `hoisted` (the
/// kernel's real type, where the kernel hoists values), the block reads and passes on the
/// call's hoisted values.
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_block_fn(
    w: &mut Writer,
    sig: &Signature,
    base: &str,
    up: &str,
    func: &str,
    restrict: &str,
    width: usize,
    hoisted: Option<ScalarType>,
) {
    let (name, lanes) = (
        format!("{base}_block{width}"),
        format!("{base}_lanes{width}"),
    );
    let target = target_attr(up, width);
    let mut params: Vec<String> = sig
        .params()
        .iter()
        .map(|p| p.c_batch_param(restrict))
        .collect();
    if let Some(real) = hoisted {
        params.push(format!("const {} *{restrict} {HOISTED}", c_scalar(real)));
    }
    w.line(&format!(
        "{func} static {target} void {name}(size_t m, {})",
        params.join(", ")
    ));
    w.line("{");
    w.push_indent(4);
    w.line("size_t l, e;");
    for p in sig.batched() {
        w.line(&format!(
            "{} {}_w[{width} * {}];",
            c_scalar(p.scalar()),
            p.batch_name(),
            p.len()
        ));
    }
    for p in sig.batched().filter(|p| p.role() == Role::Input) {
        let (batch, len) = (p.batch_name(), p.len());
        w.line(&format!("for (l = 0; l < {width}; ++l) {{"));
        w.line(&format!("    for (e = 0; e < {len}; ++e) {{"));
        w.line(&format!(
            "        {batch}_w[l * {len} + e] = {batch}[(l < m ? l : m - 1) * {len} + e];"
        ));
        w.line("    }");
        w.line("}");
    }
    let mut args: Vec<String> = sig
        .params()
        .iter()
        .map(|p| {
            if p.shared_in_batch() {
                p.batch_name().to_string()
            } else {
                format!("{}_w", p.batch_name())
            }
        })
        .collect();
    if hoisted.is_some() {
        args.push(HOISTED.into());
    }
    w.line(&format!("{lanes}({});", args.join(", ")));
    for p in sig.batched().filter(|p| p.role() == Role::Output) {
        let (batch, len) = (p.batch_name(), p.len());
        w.line("for (l = 0; l < m; ++l) {");
        w.line(&format!("    for (e = 0; e < {len}; ++e) {{"));
        w.line(&format!(
            "        {batch}[l * {len} + e] = {batch}_w[l * {len} + e];"
        ));
        w.line("    }");
        w.line("}");
    }
    w.pop_indent();
    w.line("}");
}
