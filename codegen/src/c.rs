//! The C99 emitter: a single-header library (declarations; definitions with external
//! linkage under `P_IMPLEMENTATION` or `static inline` under `P_STATIC_INLINE`),
//! branch-free straight-line code.

use crate::abi::{c_scalar, AbiParam, KernelKind, Signature};
use crate::c_lanes::HOISTED;
use crate::ir::{c_f32, fill, Counts, Id, Node, Spelling};
use crate::kernels::kernel;
use crate::sym::{Kernel, Param, ScalarType, Store};
use crate::writer::Writer;
use crate::{banner, Axes, CodegenError, KernelSpec, RobotKind};

/// C keywords (C99 and C++) that cannot name a parameter or prefix.
const RESERVED: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "class",
    "namespace",
    "template",
    "this",
    "new",
    "delete",
    "operator",
    "private",
    "public",
    "protected",
    "virtual",
    "bool",
    "true",
    "false",
    "try",
    "catch",
    "throw",
    "fn",
    "let",
    "mut",
    "ref",
    "self",
    "Self",
    "type",
    "use",
    "mod",
    "impl",
    "trait",
    "pub",
    "crate",
    "super",
    "match",
    "loop",
    "move",
    "where",
    "as",
    "in",
    "dyn",
    "async",
    "await",
    "box",
    "yield",
    "abstract",
    "final",
    "override",
    "macro",
    "priv",
    "typeof",
    "unsafe",
    "unsized",
    "virtual",
    "become",
];

/// Checks that `name` is an identifier valid in C, C++ and Rust.
pub(crate) fn check_ident(name: &str, what: &str) -> Result<(), CodegenError> {
    let bad = |reason: String| {
        Err(CodegenError::Name {
            name: name.to_string(),
            reason,
        })
    };
    let mut chars = name.chars();
    match chars.next() {
        None => return bad(format!("{what} is empty")),
        Some(c) if !(c.is_ascii_alphabetic() || c == '_') => {
            return bad(format!("{what} must start with an ASCII letter or `_`"))
        }
        _ => {}
    }
    if !chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return bad(format!(
            "{what} may hold only ASCII letters, digits and `_`"
        ));
    }
    if RESERVED.contains(&name) {
        return bad(format!("{what} is a C, C++ or Rust keyword"));
    }
    Ok(())
}

/// Checks parameter names: identifiers, distinct, and not of the temporaries' form.
pub(crate) fn check_params(kernel: &Kernel) -> Result<(), CodegenError> {
    for (i, p) in kernel.params().iter().enumerate() {
        let name = p.name();
        check_ident(name, "a kernel parameter name")?;
        let temp = name.len() > 1
            && matches!(name.as_bytes()[0], b't' | b'c' | b'm')
            && name[1..].bytes().all(|b| b.is_ascii_digit());
        if temp {
            return Err(CodegenError::Name {
                name: name.into(),
                reason: "names of the form t<N>, c<N>, m<N> are reserved for temporaries".into(),
            });
        }
        if kernel.params()[..i].iter().any(|q| q.name() == name) {
            return Err(CodegenError::Name {
                name: name.into(),
                reason: "two kernel parameters have this name".into(),
            });
        }
    }
    Ok(())
}

/// Exact round-trip C literal of a constant in `real`: a double, or for `F32` the
/// constant (folded in double) rounded once to float, with the `F` suffix.
pub(crate) fn literal(x: f64, real: ScalarType) -> String {
    if real == ScalarType::F32 {
        let f = x as f32;
        return if f.is_nan() {
            "NAN".into()
        } else if f.is_infinite() {
            if f > 0.0 { "HUGE_VALF" } else { "(-HUGE_VALF)" }.into()
        } else {
            // `{:?}` of an f32 is the shortest string that round-trips to it.
            let s = format!("{f:?}F");
            if f.is_sign_negative() {
                format!("({s})")
            } else {
                s
            }
        };
    }
    if x.is_nan() {
        "NAN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "HUGE_VAL" } else { "(-HUGE_VAL)" }.into()
    } else {
        // `{:?}` is the shortest string that round-trips, and always has `.` or `e`.
        let s = format!("{x:?}");
        if x.is_sign_negative() {
            format!("({s})")
        } else {
            s
        }
    }
}

/// Operand text of a node: a temporary, an input element or a literal.
fn operand(kernel: &Kernel, temps: &[u32], id: Id) -> String {
    match kernel.graph().node(id) {
        Node::Const(b) => literal(f64::from_bits(b), kernel.real()),
        Node::Input(n) => kernel.graph().inputs()[n as usize].to_string(),
        _ => format!("t{}", temps[id.index()]),
    }
}

/// Counts as a comment line.
pub(crate) fn counts_line(before: &Counts, after: &Counts) -> [String; 2] {
    [
        format!("operations emitted: {after}"),
        format!("operations traced before optimization: {before}"),
    ]
}

/// Whether the kernel computes a `max` or `min` (then the SSE2 helpers are written).
fn uses_minmax(kernel: &Kernel) -> bool {
    kernel
        .schedule()
        .iter()
        .any(|&id| matches!(kernel.graph().node(id), Node::Max(..) | Node::Min(..)))
}

/// The C function `static inline void name(params) { .. }` of a traced kernel, with
/// `restrict` spelled `restrict_macro` (e.g. a macro expanding to `restrict` or
/// `__restrict`, or an empty string). Needs `<math.h>` and `<stdint.h>`; if the kernel
/// uses a select, a helper `static inline double name_select(double, double, double)` is
/// emitted before it. A kernel traced for `F32` ([`crate::Tracer::new_for`]) is written
/// in `float` (inputs, temporaries, `sqrtf`..., `F` literals).
pub fn emit_c_fn(
    kernel: &Kernel,
    name: &str,
    restrict_macro: &str,
) -> Result<String, CodegenError> {
    check_ident(name, "a function name")?;
    check_params(kernel)?;
    let mut w = Writer::new();
    if uses_minmax(kernel) {
        w.line(&format!("#if {C_SSE2_MINMAX}"));
        w.line("#include <emmintrin.h>");
        w.line("#endif");
    }
    write_fn(&mut w, kernel, name, restrict_macro, "", "static inline");
    Ok(w.finish())
}

/// The C parameter list of a traced kernel.
fn c_params(kernel: &Kernel, restrict: &str) -> String {
    let r = if restrict.is_empty() {
        String::new()
    } else {
        format!("{restrict} ")
    };
    let real = c_scalar(kernel.real());
    let params: Vec<String> = kernel
        .params()
        .iter()
        .map(|p| match p {
            Param::InputArray { name, .. } => format!("const {real} *{r}{name}"),
            Param::InputScalar { name } => format!("{real} {name}"),
            Param::Output { name, ty, .. } => format!("{} *{r}{name}", c_scalar(*ty)),
        })
        .collect();
    if params.is_empty() {
        "void".to_string()
    } else {
        params.join(", ")
    }
}

/// Which parameters the kernel reads (outputs: false).
pub(crate) fn c_params_used(kernel: &Kernel) -> Vec<bool> {
    let g = kernel.graph();
    let mut u = vec![false; kernel.params().len()];
    for &id in &kernel.schedule() {
        if let Node::Input(n) = g.node(id) {
            let arr = &g.inputs()[n as usize].array;
            if let Some(i) = kernel.params().iter().position(|p| p.name() == arr) {
                u[i] = true;
            }
        }
    }
    u
}

/// Which nodes are read as numbers, by an operation or a value store (a flag read only by
/// status words stays an integer).
pub(crate) fn doubles_read(kernel: &Kernel) -> Vec<bool> {
    let g = kernel.graph();
    let mut as_double = vec![false; g.len()];
    for &id in &kernel.schedule() {
        for a in g.node(id).args() {
            as_double[a.index()] = true;
        }
    }
    for s in kernel.stores().iter().flatten() {
        if let Store::Value(v) = s {
            as_double[v.index()] = true;
        }
    }
    as_double
}

/// The condition under which the fmax/fmin helpers use SSE/SSE2 (`<emmintrin.h>`).
pub(crate) const C_SSE2_MINMAX: &str = "defined(__SSE2__) || defined(_M_X64)";

/// `static inline` helpers `name_fmax` / `name_fmin` with C99 fmax/fmin's semantics (a
/// NaN operand yields the other one): glibc's fmax is a library call that GCC does not
/// inline: 157 calls in the order-3 IK, 7 % of its instructions (callgrind). With SSE2 they are
/// `maxsd`/`minsd` and a NaN mask (no branch, no call); elsewhere fmax/fmin themselves
/// (aarch64 compilers inline them as `fmaxnm`/`fminnm`).
fn write_minmax_helpers(w: &mut Writer, name: &str, f32: bool, lead: &str) {
    let (real, v, sfx, ps, cvt) = if f32 {
        ("float", "__m128", "ss", "ps", "_mm_cvtss_f32")
    } else {
        ("double", "__m128d", "sd", "pd", "_mm_cvtsd_f64")
    };
    // The operands broadcast (`_mm_set1`), not zero-extended (`_mm_set_sd`): only lane 0
    // is read, and GCC's zero-extension, a register-to-register `vmovq`, is an illegal
    // opcode to valgrind 3.19 (tests/cli/sanitize.rs runs the C controller under it).
    let libm = if f32 { "f" } else { "" };
    // The `_ord` pair, for where `a` is never NaN (Graph::never_nan: the status bound's
    // maxima): one max/min, `maxsd b, a` keeping `a` where unordered, fmax's result then.
    let pairs = [
        (
            "/* C99 fmax / fmin (a NaN operand yields the other one) without a library call: SSE2 max/min and a NaN mask, no branch. */",
            "",
            vec![
                format!("const {v} x = _mm_set1_{ps}(a), y = _mm_set1_{ps}(b);"),
                format!("const {v} n = _mm_cmpunord_{sfx}(x, x);"),
                format!("return {cvt}(_mm_or_{ps}(_mm_and_{ps}(n, y), _mm_andnot_{ps}(n, _mm_OP_{sfx}(y, x))));"),
            ],
        ),
        (
            "/* The same where a is never NaN: one SSE2 max/min. */",
            "_ord",
            vec![format!("return {cvt}(_mm_OP_{sfx}(_mm_set1_{ps}(b), _mm_set1_{ps}(a)));")],
        ),
    ];
    for (comment, suffix, sse2) in pairs {
        w.line(comment);
        for (op, f) in [("max", "fmax"), ("min", "fmin")] {
            w.line(&format!(
                "{lead} {real} {name}_{f}{suffix}({real} a, {real} b)"
            ));
            w.line("{");
            w.line(&format!("#if {C_SSE2_MINMAX}"));
            w.push_indent(4);
            for l in &sse2 {
                w.line(&l.replace("_mm_OP_", &format!("_mm_{op}_")));
            }
            w.pop_indent();
            w.line("#else");
            w.push_indent(4);
            w.line(&format!("return {f}{libm}(a, b);"));
            w.pop_indent();
            w.line("#endif");
            w.line("}");
        }
    }
    w.blank();
}

/// Writes the definition of `name`: `attrs` (e.g. `P_FUNC`, may be empty) and `linkage`
/// (e.g. `static inline`, may be empty) before `void`.
fn write_fn(
    w: &mut Writer,
    kernel: &Kernel,
    name: &str,
    restrict: &str,
    attrs: &str,
    linkage: &str,
) {
    let g = kernel.graph();
    let schedule = kernel.schedule();
    let stores = kernel.stores();
    let uses_select = schedule
        .iter()
        .any(|&id| matches!(g.node(id), Node::Select(..)));
    let select_fn = format!("{name}_select");
    let uses_minmax = uses_minmax(kernel);
    let f32 = kernel.real() == ScalarType::F32;
    let real = c_scalar(kernel.real());
    let spell = |t: &str| -> String {
        if f32 {
            c_f32(t)
        } else {
            t.to_string()
        }
    };
    let lead = |s: &str| {
        [attrs, s]
            .iter()
            .filter(|x| !x.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join(" ")
    };
    if uses_select {
        w.line("/* a where c != 0, else b: a bit mask, not a branch (union punning is defined in C99 and supported by C++ compilers). */");
        let (word, zero) = if f32 {
            ("uint32_t", "0.0F")
        } else {
            ("uint64_t", "0.0")
        };
        w.line(&format!(
            "{} {real} {select_fn}({real} c, {real} a, {real} b)",
            lead("static inline")
        ));
        w.line("{");
        w.push_indent(4);
        w.line(&format!("union {{ {real} d; {word} u; }} x, y, r;"));
        w.line(&format!(
            "const {word} m = ({word})0 - ({word})(c != {zero});"
        ));
        w.line("x.d = a;");
        w.line("y.d = b;");
        w.line("r.u = (x.u & m) | (y.u & ~m);");
        w.line("return r.d;");
        w.pop_indent();
        w.line("}");
        w.blank();
    }
    if uses_minmax {
        write_minmax_helpers(w, name, f32, &lead("static inline"));
    }
    for l in counts_line(&kernel.counts_before(), &kernel.counts_after()) {
        w.line(&format!("/* {l} */"));
    }
    let head = lead(linkage);
    let head = if head.is_empty() {
        String::new()
    } else {
        format!("{head} ")
    };
    w.line(&format!(
        "{head}void {name}({})",
        c_params(kernel, restrict)
    ));
    w.line("{");
    w.push_indent(4);
    // Unused inputs would trip -Wunused-parameter.
    for (p, used) in kernel.params().iter().zip(c_params_used(kernel)) {
        if !used && !matches!(p, Param::Output { .. }) {
            w.line(&format!("(void){};", p.name()));
        }
    }
    let as_double = doubles_read(kernel);
    let temps = kernel.temp_numbers();
    let never_nan = g.never_nan();
    for &id in &schedule {
        let node = g.node(id);
        let Some(info) = node.info() else {
            continue;
        };
        let t = temps[id.index()];
        let ops: Vec<String> = node.args().map(|a| operand(kernel, &temps, a)).collect();
        let expr = match info.c {
            Spelling::Value(f) => fill(&spell(f), &ops),
            // Comparisons go through an int so compilers emit setcc, not a branch.
            Spelling::Flag(f) => {
                w.line(&format!("const int c{t} = {};", fill(&spell(f), &ops)));
                if !as_double[id.index()] {
                    continue;
                }
                format!("({real})c{t}")
            }
            Spelling::Select => fill(&format!("{select_fn}($0, $1, $2)"), &ops),
        };
        // fmax/fmin through the helpers: glibc's are calls (GCC inlines neither); the
        // `_ord` ones without a NaN test where an operand is never NaN (it goes first).
        let expr = match (node, g.ordered_first(&never_nan, id)) {
            (Node::Max(..) | Node::Min(..), Some((a, b))) => {
                let f = format!("f{}", node.head().expect("an operation"));
                let (a, b) = (operand(kernel, &temps, a), operand(kernel, &temps, b));
                format!("{name}_{f}_ord({a}, {b})")
            }
            (Node::Max(..), None) => fill(&format!("{name}_fmax($0, $1)"), &ops),
            (Node::Min(..), None) => fill(&format!("{name}_fmin($0, $1)"), &ops),
            _ => expr,
        };
        w.line(&format!("const {real} t{t} = {expr};"));
    }
    let outputs = kernel.params().iter().filter_map(|p| match p {
        Param::Output { name, ty, .. } => Some((name, ty)),
        _ => None,
    });
    for ((name, ty), stores) in outputs.zip(&stores) {
        for (i, s) in stores.iter().enumerate() {
            let x = match s {
                Store::Value(v) => {
                    let x = operand(kernel, &temps, *v);
                    match ty {
                        ScalarType::F64 | ScalarType::F32 if *ty == kernel.real() => x,
                        ScalarType::F64 | ScalarType::F32 => format!("({}){x}", c_scalar(*ty)),
                        ScalarType::U32 => format!("(uint32_t){x}"),
                    }
                }
                // Status words: integer or/shift of the comparison ints.
                Store::Word(word) => word.render(
                    |f| format!("(uint32_t)c{}", temps[f.index()]),
                    |n| format!("{n}u"),
                ),
            };
            w.line(&format!("{name}[{i}] = {x};"));
        }
    }
    w.pop_indent();
    w.line("}");
}

/// The text of a robot name safe inside a `/* */` or `//` comment: printable ASCII other
/// than `*`, `/`, `?` and `\` is kept, anything else becomes `\u{..}` (so `*/`, `/*`,
/// trigraphs such as `??/` and line breaks cannot occur).
pub(crate) fn comment_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if (c.is_ascii_graphic() || c == ' ') && !matches!(c, '*' | '/' | '?' | '\\') {
                c.to_string()
            } else {
                format!("\\u{{{:x}}}", c as u32)
            }
        })
        .collect()
}

/// The `_AT` macro of a parameter: the row-major offset of an element.
fn at_macro(up: &str, name: &str, p: &AbiParam) -> String {
    let args: Vec<&str> = p.axes().iter().map(|a| a.index).collect();
    let mut expr = format!("({})", args[0]);
    for a in &p.axes()[1..] {
        expr = format!("({expr} * {} + ({}))", a.len, a.index);
    }
    format!("#define {up}_{name}({}) {expr}", args.join(", "))
}

/// The header of DESIGN.md "C" for `spec`.
pub(crate) fn header(
    spec: &KernelSpec,
    prefix: &str,
    options: &crate::EmitOptions,
) -> Result<String, CodegenError> {
    check_ident(prefix, "the prefix")?;
    spec.validate()?;
    let up = prefix.to_ascii_uppercase();
    let k = spec.k();
    let kinds = &options.kinds(&spec.axes)[..];
    let sigs: Vec<Signature> = kinds
        .iter()
        .map(|kind| kind.signature_for(k, &spec.axes, spec.scalar))
        .collect();
    let kernels = kinds
        .iter()
        .map(|&kind| kernel(kind, spec))
        .collect::<Result<Vec<_>, _>>()?;
    // Every buffer once (ik and fk share the target layout).
    let mut buffers: Vec<(KernelKind, &AbiParam)> = Vec::new();
    for sig in &sigs {
        for p in sig.params() {
            if !buffers.iter().any(|(_, q)| q.len_macro() == p.len_macro()) {
                buffers.push((sig.kind(), p));
            }
        }
    }
    let mut w = Writer::new();
    w.line("/*");
    for l in banner(spec) {
        w.line(&format!(" * {l}"));
    }
    w.line(" *");
    match spec.axes.robot() {
        RobotKind::Chain3C => {
            w.line(" * Closed-form inverse (ik) and forward (fk) kinematics of a 3C chain on the");
            w.line(" * hyper-state, straight-line code: no loops, no branches, no allocation.");
        }
        RobotKind::Opw => {
            w.line(
                " * Closed-form inverse (ik, all 8 branches) and forward (fk) kinematics of an OPW",
            );
            w.line(
                " * arm (6R, ortho-parallel, spherical wrist) on the hyper-state, straight-line",
            );
            w.line(
                " * code: no loops, no branches, no allocation. Branch slot = 4 shoulder (0 front,",
            );
            w.line(" * 1 back) + 2 elbow (0 up, 1 down) + wrist (0 no flip, 1 flip), as hmd_runtime::OpwArm.");
        }
    }
    w.line(" *");
    w.line(" * Use as a single-header library: in exactly one C or C++ file write");
    w.line(&format!(" *     #define {up}_IMPLEMENTATION"));
    w.line(" * before including this header to define the functions there (external linkage);");
    w.line(" * everywhere else the header only declares them. Or define");
    w.line(&format!(
        " * {up}_STATIC_INLINE before every inclusion for static inline definitions in each"
    ));
    w.line(&format!(
        " * file. {up}_FUNC (empty unless defined before) precedes every function, e.g."
    ));
    w.line(" * __device__ or a section attribute. The definitions refuse -ffast-math,");
    w.line(" * -ffinite-math-only and -fassociative-math (#error): those remove the finiteness");
    w.line(" * test or reorder the argument reduction of sin and cos, and wrong results would");
    w.line(" * report valid. Any -O level and -march: the instruction-set copies add AVX2 + FMA");
    w.line(" * or AVX-512 to the command line's instruction set.");
    w.line(" *");
    w.line(&format!(
        " * Buffers: flat arrays, row major over the axes listed (the last varies fastest), K = {up}_K"
    ));
    w.line(" * Taylor coefficients, part 0 the real and 1 the dual part of an HMD number; the");
    w.line(&format!(
        " * buffers of one call must not overlap ({up}_RESTRICT is restrict); _AT macros give offsets."
    ));
    for (kind, p) in &buffers {
        let at = p
            .at_macro()
            .map(|m| format!(", {up}_{m}"))
            .unwrap_or_default();
        w.line(&format!(
            " *   {} {}: {}[{} = {}], {}{at};",
            kind.c_suffix(),
            p.name(),
            c_scalar(p.scalar()),
            up_len(&up, p),
            p.len(),
            p.layout()
        ));
        w.line(&format!(" *     {}.", p.doc()));
    }
    if spec.axes == Axes::OpwRuntime {
        w.line(" *   The params must be those of a valid arm (hmd_runtime::OpwArm::new: c2 > 0,");
        w.line(
            " *   sqrt(a2^2 + c3^2) > 0, offsets wrapped into (-pi, pi], signs +1.0 or -1.0): the",
        );
        w.line(" *   IK tests them too: with parameters that fail, no branch is REGULAR or NONDEGENERATE");
        w.line(&format!(
            " *   ({prefix}_check_params tells which condition fails)."
        ));
    }
    if spec.axes == Axes::Runtime {
        w.line(" *   The axes must be unit lines (moments orthogonal to the directions), u2 not");
        w.line(&format!(
            " *   parallel to u1 or u3 ({prefix}_check_axes tells which fails): where they are not,"
        ));
        w.line(" *   the IK reports no branch REGULAR or NONDEGENERATE, so none valid.");
    }
    w.line(" */");
    let guard = format!("{up}_HMD_H");
    w.line(&format!("#ifndef {guard}"));
    w.line(&format!("#define {guard}"));
    w.blank();
    w.line("#include <math.h>");
    w.line("#include <stddef.h>");
    w.line("#include <stdint.h>");
    w.blank();
    let rm = format!("{up}_RESTRICT");
    w.line(&format!("#ifndef {rm}"));
    w.line("#if defined(__cplusplus)");
    w.line(&format!("#define {rm} __restrict"));
    w.line("#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 199901L");
    w.line(&format!("#define {rm} restrict"));
    w.line("#else");
    w.line(&format!("#define {rm}"));
    w.line("#endif");
    w.line("#endif");
    w.blank();
    let func = format!("{up}_FUNC");
    let linkage = format!("{up}_LINKAGE");
    w.line(&format!("#ifndef {func}"));
    w.line(&format!("#define {func}"));
    w.line("#endif");
    w.line(&format!("#ifdef {up}_STATIC_INLINE"));
    w.line(&format!("#define {linkage} static inline"));
    w.line("#else");
    w.line(&format!("#define {linkage}"));
    w.line("#endif");
    let always = format!("{up}_ALWAYS_INLINE");
    w.line(&format!(
        "/* {always}: the single-call body is inlined into every entry point (and so compiled for each instruction set of {up}_DISPATCH). */"
    ));
    w.line(&format!("#ifndef {always}"));
    w.line("#if defined(__GNUC__) || defined(__clang__)");
    w.line(&format!("#define {always} __attribute__((always_inline))"));
    w.line("#else");
    w.line(&format!("#define {always}"));
    w.line("#endif");
    w.line("#endif");
    for l in dispatch_macro(&up) {
        w.line(&l);
    }
    for l in crate::c_lanes::lanes_macro(&up) {
        w.line(&l);
    }
    w.blank();
    let mut defs: Vec<(String, String)> = vec![
        ("ORDER".into(), spec.order.to_string()),
        ("K".into(), k.to_string()),
        // The element type of the floating-point buffers (`double`, or `float` for
        // `--scalar float`), for code that declares them.
        ("SCALAR".into(), c_scalar(spec.scalar).to_string()),
    ];
    for (_, p) in &buffers {
        defs.push((p.len_macro(), p.len().to_string()));
    }
    if spec.axes == Axes::Runtime {
        use hmd_runtime::{AXES_U1_U2, AXES_U2_U3, AXES_UNIT, AXES_VALID};
        defs.push(("AXES_UNIT".into(), format!("{AXES_UNIT}u")));
        defs.push(("AXES_U1_U2".into(), format!("{AXES_U1_U2}u")));
        defs.push(("AXES_U2_U3".into(), format!("{AXES_U2_U3}u")));
        defs.push(("AXES_VALID".into(), format!("{AXES_VALID}u")));
    }
    if spec.axes == Axes::OpwRuntime {
        use hmd_runtime::{
            OPW_PARAMS_C2, OPW_PARAMS_FINITE, OPW_PARAMS_FOREARM, OPW_PARAMS_SIGNS,
            OPW_PARAMS_VALID,
        };
        defs.push(("PARAMS_FINITE".into(), format!("{OPW_PARAMS_FINITE}u")));
        defs.push(("PARAMS_C2".into(), format!("{OPW_PARAMS_C2}u")));
        defs.push(("PARAMS_FOREARM".into(), format!("{OPW_PARAMS_FOREARM}u")));
        defs.push(("PARAMS_SIGNS".into(), format!("{OPW_PARAMS_SIGNS}u")));
        defs.push(("PARAMS_VALID".into(), format!("{OPW_PARAMS_VALID}u")));
    }
    for (n, v) in [
        ("REACHABLE", "1u"),
        ("REGULAR", "2u"),
        ("NONDEGENERATE", "4u"),
        ("FINITE", "8u"),
        ("VALID", "15u"),
    ] {
        defs.push((n.into(), v.into()));
    }
    for (n, v) in defs {
        w.line(&format!("#define {up}_{n} {v}"));
    }
    for (_, p) in &buffers {
        if let Some(m) = p.at_macro() {
            w.line(&at_macro(&up, m, p));
        }
    }
    w.blank();
    w.line("#ifdef __cplusplus");
    w.line("extern \"C\" {");
    w.line("#endif");
    w.blank();
    for sig in &sigs {
        w.line(&format!("/* {} */", sig.doc()));
        w.line(&format!(
            "{func} {linkage} void {prefix}_{}({});",
            sig.kind().c_suffix(),
            sig.c_params(&rm)
        ));
        if sig.has_batch() {
            w.line(&format!("/* {} */", batch_doc(sig, &up)));
            w.line(&format!(
                "{func} {linkage} void {prefix}_{}_many({});",
                sig.kind().c_suffix(),
                sig.c_batch_params(&rm)
            ));
        }
        w.blank();
    }
    w.line("#ifdef __cplusplus");
    w.line("}");
    w.line("#endif");
    w.blank();
    w.line(&format!("#endif /* {guard} */"));
    w.blank();
    let defined = format!("{up}_HMD_DEFINED");
    w.line(&format!(
        "#if (defined({up}_IMPLEMENTATION) || defined({up}_STATIC_INLINE)) && !defined({defined})"
    ));
    w.line(&format!("#define {defined}"));
    w.line("#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)");
    w.line(&format!(
        "#error \"{prefix}: do not compile the kernels with -ffast-math or -ffinite-math-only: they remove the finiteness test, and a NaN target would report valid\""
    ));
    w.line("#endif");
    // -fassociative-math (also in -funsafe-math-optimizations) folds the Cody-Waite
    // reduction of the lanes' sin/cos away: batch results off by O(1), reported valid.
    w.line("#if defined(__ASSOCIATIVE_MATH__)");
    w.line(&format!(
        "#error \"{prefix}: do not compile the kernels with -fassociative-math or -funsafe-math-optimizations: they reorder the argument reduction of sin and cos, and wrong batch results would report valid\""
    ));
    w.line("#endif");
    // For the fmax/fmin helpers (before extern "C": C++ compilers' intrinsics headers
    // declare C++ overloads).
    w.line(&format!("#if {C_SSE2_MINMAX}"));
    w.line("#include <emmintrin.h>");
    w.line("#endif");
    // For the 8- and 4-lane max/min (AVX-512, AVX2 intrinsics in their target functions).
    w.line(&format!("#if {up}_LANES_X86"));
    w.line("#include <immintrin.h>");
    w.line("#endif");
    w.blank();
    // GCC at -O3 warns that a lane vector filled element by element in a partial block
    // "may be used uninitialized": every lane is written first (valgrind: no
    // uninitialized read), so the warning is off in the definitions, and only there.
    w.line("#if defined(__GNUC__) && !defined(__clang__)");
    w.line("#pragma GCC diagnostic push");
    w.line("#pragma GCC diagnostic ignored \"-Wmaybe-uninitialized\"");
    w.line("#endif");
    w.line("#ifdef __cplusplus");
    w.line("extern \"C\" {");
    w.line("#endif");
    w.blank();
    w.line(&format!("#if {up}_LANES"));
    for (width, _) in crate::c_lanes::WIDTHS {
        crate::c_lanes::write_helpers(&mut w, &up, spec.scalar, width);
    }
    w.line("#endif");
    w.blank();
    for (sig, kernel) in sigs.iter().zip(&kernels) {
        let name = format!("{prefix}_{}", sig.kind().c_suffix());
        debug_assert_eq!(
            c_params(kernel, &rm),
            sig.c_params(&rm),
            "{name} as the ABI states"
        );
        let body = format!("{name}_body");
        w.line(&format!(
            "/* The straight-line body of {name} (inlined into {name}{}). */",
            if sig.has_batch() {
                format!(" and {name}_many")
            } else {
                String::new()
            }
        ));
        write_fn(
            &mut w,
            kernel,
            &body,
            &rm,
            &func,
            &format!("static inline {always}"),
        );
        w.blank();
        let dispatch = format!("{up}_DISPATCH");
        let args: Vec<&str> = sig.params().iter().map(|p| p.name()).collect();
        let params = sig.c_params(&rm);
        let call = format!("    {body}({});", args.join(", "));
        // P_IFUNC: one copy per instruction set and an ifunc choosing one at load time.
        w.line(&format!("#if {up}_IFUNC"));
        w.line(&format!("typedef void {name}_fn({params});"));
        for (copy, target) in [
            ("v4", format!("{up}_SCALAR_V4")),
            ("v3", format!("{up}_SCALAR_V3")),
            ("base", String::new()),
        ] {
            if copy == "v4" {
                w.line(&format!("#if {up}_IFUNC_V4"));
            }
            w.line(&format!("static {target} void {name}_{copy}({params})"));
            w.line("{");
            w.line(&call);
            w.line("}");
            if copy == "v4" {
                w.line("#endif");
            }
        }
        w.line(&format!(
            "{up}_RESOLVER static {name}_fn *{name}_resolve(void)"
        ));
        w.line("{");
        w.line("    __builtin_cpu_init();");
        w.line(&format!("#if {up}_IFUNC_V4"));
        w.line(&format!("    if ({up}_CPU_V4) return {name}_v4;"));
        w.line("#endif");
        w.line(&format!(
            "    return {up}_CPU_V3 ? {name}_v3 : {name}_base;"
        ));
        w.line("}");
        w.line(&format!("/* {} */", sig.doc()));
        w.line(&format!(
            "{func} {linkage} void {name}({params}) __attribute__((ifunc(\"{name}_resolve\")));"
        ));
        w.line("#else");
        w.line(&format!("/* {} */", sig.doc()));
        w.line(&format!(
            "{func} {linkage} {dispatch} void {name}({params})"
        ));
        w.line("{");
        w.line(&call);
        w.line("}");
        w.line("#endif");
        w.blank();
        if sig.has_batch() {
            let args: Vec<String> = sig
                .params()
                .iter()
                .map(|p| {
                    if p.shared_in_batch() {
                        p.name().to_string()
                    } else {
                        format!("{} + i * {}", p.batch_name(), up_len(&up, p))
                    }
                })
                .collect();
            let lanes = crate::c_lanes::has_lanes(kernel);
            let shared = sig.shared_names();
            let hoist = kernel.hoist(&shared);
            let hoisted = (!hoist.values.is_empty()).then_some(kernel.real());
            if lanes {
                w.line(&format!("#if {up}_LANES"));
                for (width, target) in crate::c_lanes::WIDTHS {
                    // The AVX-512 and AVX2 widths exist only where the batch dispatches to
                    // them (unused static functions would trip -Wunused-function): on x86-64,
                    // unless a constant P_LANES_WIDTH caps them out (P_LANES_8, P_LANES_4).
                    if !target.is_empty() {
                        w.line(&format!("#if {up}_LANES_{width}"));
                    }
                    let lanes_fn = format!("{name}_lanes{width}");
                    w.line(&format!(
                        "/* The body of {name} on {width} items at once (vector lanes). */"
                    ));
                    crate::c_lanes::write_lanes_fn(
                        &mut w,
                        kernel,
                        sig,
                        &lanes_fn,
                        &up,
                        (&func, &rm),
                        width,
                        crate::c_lanes::LanesPart::Items(&hoist),
                    );
                    w.blank();
                    if hoisted.is_some() {
                        w.line(&format!(
                            "/* The {} values of {name} that read only {} (and constants), once per {name}_many call. */",
                            hoist.values.len(),
                            shared.join(", ")
                        ));
                        crate::c_lanes::write_lanes_fn(
                            &mut w,
                            kernel,
                            sig,
                            &format!("{name}_shared{width}"),
                            &up,
                            (&func, &rm),
                            width,
                            crate::c_lanes::LanesPart::Shared(&hoist),
                        );
                        w.blank();
                    }
                    w.line(&format!(
                        "/* The last m items (1 to {}) of {name}_many's buffers through {lanes_fn}. */",
                        width - 1
                    ));
                    crate::c_lanes::write_block_fn(
                        &mut w, sig, &name, &up, &func, &rm, width, hoisted,
                    );
                    if !target.is_empty() {
                        w.line("#endif");
                    }
                    w.blank();
                }
                w.line("#endif");
                w.blank();
            }
            w.line(&format!("/* {} */", batch_doc(sig, &up)));
            // With lanes the batch dispatches by width itself; without, it loops over the
            // (dispatched) single call.
            w.line(&format!(
                "{func} {linkage} void {name}_many({})",
                sig.c_batch_params(&rm)
            ));
            w.line("{");
            w.line("    size_t i;");
            let loop_over = |w: &mut Writer, width: usize, indent: &str| {
                let mut block_args = args.clone();
                if let Some(real) = hoisted {
                    // Not on n = 0: the shared buffers need not be readable then.
                    w.line(&format!(
                        "{indent}{} {HOISTED}[{}];",
                        c_scalar(real),
                        hoist.values.len()
                    ));
                    w.line(&format!("{indent}if (n == 0) return;"));
                    w.line(&format!(
                        "{indent}{name}_shared{width}({}, {HOISTED});",
                        shared.join(", ")
                    ));
                    block_args.push(HOISTED.into());
                }
                w.line(&format!(
                    "{indent}for (i = 0; i + {width} <= n; i += {width}) {{"
                ));
                w.line(&format!(
                    "{indent}    {name}_lanes{width}({});",
                    block_args.join(", ")
                ));
                w.line(&format!("{indent}}}"));
                w.line(&format!(
                    "{indent}if (i < n) {name}_block{width}(n - i, {});",
                    block_args.join(", ")
                ));
            };
            if lanes {
                w.line(&format!("#if {up}_LANES && {up}_LANES_X86"));
                // P_LANES_WIDTH caps the CPU's widest: a width the CPU lacks is never run
                // (forcing 8 on an AVX2 CPU gives 4, not an illegal instruction).
                w.line(&format!(
                    "    const int cpu_width = {up}_CPU_V4 ? 8 : {up}_CPU_V3 ? 4 : 2;"
                ));
                w.line(&format!(
                    "    const int width = {up}_LANES_WIDTH > 0 && {up}_LANES_WIDTH < cpu_width ? {up}_LANES_WIDTH : cpu_width;"
                ));
                // A width left out of the build by a constant cap is never chosen here (and
                // with both out, `width` is read by none of the branches).
                w.line("    (void)width;");
                for (wide, _) in crate::c_lanes::WIDTHS.iter().filter(|(_, t)| !t.is_empty()) {
                    w.line(&format!("#if {up}_LANES_{wide}"));
                    w.line(&format!("    if (width == {wide}) {{"));
                    loop_over(&mut w, *wide, "        ");
                    w.line("    } else");
                    w.line("#endif");
                }
                w.line("    {");
                loop_over(&mut w, 2, "        ");
                w.line("    }");
                w.line(&format!("#elif {up}_LANES"));
                loop_over(&mut w, 2, "    ");
                w.line("#else");
            }
            w.line("    for (i = 0; i < n; ++i) {");
            w.line(&format!("        {name}({});", args.join(", ")));
            w.line("    }");
            if lanes {
                w.line("#endif");
            }
            w.line("}");
            w.blank();
        }
    }
    w.line("#ifdef __cplusplus");
    w.line("}");
    w.line("#endif");
    w.line("#if defined(__GNUC__) && !defined(__clang__)");
    w.line("#pragma GCC diagnostic pop");
    w.line("#endif");
    w.blank();
    w.line(&format!(
        "#endif /* {up}_IMPLEMENTATION || {up}_STATIC_INLINE */"
    ));
    Ok(w.finish())
}

/// `P_NAME_LEN` of a buffer.
fn up_len(up: &str, p: &AbiParam) -> String {
    format!("{up}_{}", p.len_macro())
}

/// The comment of a batch entry point.
fn batch_doc(sig: &Signature, up: &str) -> String {
    let per: Vec<String> = sig
        .batched()
        .map(|p| format!("{} n x {}", p.batch_name(), up_len(up, p)))
        .collect();
    format!(
        "Batch of {}: n items (any n, 0 included) back to back, {}{}; item i as the single call on the i-th buffers (the same body: status identical, coefficients equal to rounding, bit for bit without lanes and FMA contraction).",
        sig.kind().c_suffix(),
        per.join(", "),
        sig.params()
            .iter()
            .find(|p| p.shared_in_batch())
            .map(|p| format!("; {} shared by all", p.name()))
            .unwrap_or_default()
    )
}

/// The run-time selection of the instruction set of the single calls, and `P_CPU_V4` /
/// `P_CPU_V3` (the CPU checks the batch lanes share). On x86-64 ELF targets with GCC >= 12
/// or Clang >= 14 (`P_IFUNC`), each entry point has three copies, x86-64-v4 with 256-bit
/// vectors at most (`P_SCALAR_V4`), x86-64-v3 (AVX2 + FMA) and the baseline, behind an
/// ifunc that picks one at load time from cpuid. The v4 copy is for AVX-512VL's 32 vector
/// registers (fewer spills), compiled without GCC's SLP vectorizer and with vectors of 256
/// bits at most: with them, GCC pairs scalar operations into 2-lane vectors at some orders
/// (more instructions and spills than the v3 copy: 0.81x its speed at order 10 on Zen 4)
/// and writes a few 512-bit stores, which on Intel close port 1's vector unit for a while
/// (the likely reason GCC's plain v4 copy measured 1.13x-1.34x slower than v3 on Sapphire
/// Rapids). Clang (not measured) gets no v4 copy. `P_NO_DISPATCH` gives plain baseline
/// code; a `P_DISPATCH` defined first is put on the one plain definition instead.
fn dispatch_macro(up: &str) -> Vec<String> {
    let d = format!("{up}_DISPATCH");
    let i = format!("{up}_IFUNC");
    vec![
        format!("/* {i}: on x86-64 ELF targets with GCC >= 12 or Clang >= 14, each entry point has three"),
        " * copies, x86-64-v4 with vectors of 256 bits at most (AVX-512VL's 32 registers: fewer spills),".into(),
        " * x86-64-v3 (AVX2 + FMA) and the baseline, and an ifunc chooses one at load time from cpuid.".into(),
        format!(" * Define {up}_NO_DISPATCH before the first inclusion for plain baseline code, or {d} (an"),
        " * attribute, or empty) to have one plain definition carrying it. In GNU C modes (GCC's default".into(),
        " * -ffp-contract=fast) the FMA copies contract a*b+c, so their results may differ from the".into(),
        " * baseline's in the last bits; ISO modes (-std=c99) and -ffp-contract=off keep them equal. */".into(),
        format!("#ifndef {i}"),
        format!("#if !defined({d}) && !defined({up}_NO_DISPATCH) && defined(__x86_64__) && defined(__ELF__) && \\"),
        "    !defined(__CUDACC__) && \\".into(),
        "    ((defined(__clang__) && __clang_major__ >= 14) || (!defined(__clang__) && defined(__GNUC__) && __GNUC__ >= 12))".into(),
        format!("#define {i} 1"),
        "#else".into(),
        format!("#define {i} 0"),
        "#endif".into(),
        "#endif".into(),
        format!("#ifndef {d}"),
        format!("#define {d}"),
        "#endif".into(),
        format!("#if {i}"),
        format!("/* {up}_IFUNC_V4: whether the x86-64-v4 copy exists (GCC; with Clang, not measured, the v3"),
        " * copy serves AVX-512 CPUs). Without the SLP vectorizer: at orders 2-4 and 10 it pairs scalar".into(),
        " * operations into 2-lane vectors there, with more instructions and spills than without. */".into(),
        "#ifdef __clang__".into(),
        format!("#define {up}_IFUNC_V4 0"),
        "#else".into(),
        format!("#define {up}_IFUNC_V4 1"),
        format!("#define {up}_SCALAR_V4 __attribute__((target(\"avx512f,avx512dq,avx512vl,avx512bw,avx2,fma,prefer-vector-width=256\"), optimize(\"no-tree-slp-vectorize\")))"),
        "#endif".into(),
        format!("#define {up}_SCALAR_V3 __attribute__((target(\"avx2,fma\")))"),
        format!("/* {up}_RESOLVER: the resolvers run while the program is being relocated, before any"),
        " * sanitizer, profiler or stack-protector runtime is set up: no instrumentation there. */".into(),
        format!("#define {up}_RESOLVER __attribute__((no_sanitize(\"address\", \"thread\", \"undefined\"), \\"),
        "    no_stack_protector, no_instrument_function))".into(),
        "#endif".into(),
        format!("/* {up}_CPU_V4 / {up}_CPU_V3: whether this CPU runs x86-64-v4 (AVX-512 F, DQ, VL, BW) or"),
        " * AVX2 + FMA code (GCC/Clang on x86-64). */".into(),
        "#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))".into(),
        format!("#define {up}_CPU_V4 (__builtin_cpu_supports(\"avx512f\") && __builtin_cpu_supports(\"avx512dq\") && \\"),
        "    __builtin_cpu_supports(\"avx512vl\") && __builtin_cpu_supports(\"avx512bw\"))".into(),
        format!("#define {up}_CPU_V3 (__builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\"))"),
        "#endif".into(),
    ]
}
