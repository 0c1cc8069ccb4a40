//! The C99 emitter: header-only, `static inline`, branch-free straight-line code.

use crate::ir::{Counts, Id, Node};
use crate::sym::{Kernel, Param, ScalarType};
use crate::writer::Writer;
use crate::{banner, check_axes_kernel, fk_kernel, ik_kernel, Axes, CodegenError, KernelSpec};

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
    for (i, p) in kernel.params.iter().enumerate() {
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
        if kernel.params[..i].iter().any(|q| q.name() == name) {
            return Err(CodegenError::Name {
                name: name.into(),
                reason: "two kernel parameters have this name".into(),
            });
        }
    }
    Ok(())
}

/// Exact round-trip C literal of a double.
fn literal(x: f64) -> String {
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
    match kernel.graph.node(id) {
        Node::Const(b) => literal(f64::from_bits(b)),
        Node::Input(n) => kernel.graph.inputs()[n as usize].to_string(),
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

/// The C function `static inline void name(params) { .. }` of a traced kernel, with
/// `restrict` spelled `restrict_macro` (e.g. a macro expanding to `restrict` or
/// `__restrict`, or an empty string). Needs `<math.h>` and `<stdint.h>`; if the kernel
/// uses a select, a helper `static inline double name_select(double, double, double)` is
/// emitted before it.
pub fn emit_c_fn(
    kernel: &Kernel,
    name: &str,
    restrict_macro: &str,
) -> Result<String, CodegenError> {
    check_ident(name, "a function name")?;
    check_params(kernel)?;
    let mut w = Writer::new();
    write_fn(&mut w, kernel, name, restrict_macro);
    Ok(w.finish())
}

fn write_fn(w: &mut Writer, kernel: &Kernel, name: &str, restrict: &str) {
    let g = &kernel.graph;
    let schedule = kernel.schedule();
    let uses_select = schedule
        .iter()
        .any(|&id| matches!(g.node(id), Node::Select(..)));
    let select_fn = format!("{name}_select");
    if uses_select {
        w.line("/* a where c != 0, else b: a bit mask, not a branch (union punning is defined in C99 and supported by C++ compilers). */");
        w.line(&format!(
            "static inline double {select_fn}(double c, double a, double b)"
        ));
        w.line("{");
        w.push_indent(4);
        w.line("union { double d; uint64_t u; } x, y, r;");
        w.line("const uint64_t m = (uint64_t)0 - (uint64_t)(c != 0.0);");
        w.line("x.d = a;");
        w.line("y.d = b;");
        w.line("r.u = (x.u & m) | (y.u & ~m);");
        w.line("return r.d;");
        w.pop_indent();
        w.line("}");
        w.blank();
    }
    for l in counts_line(&kernel.counts_before(), &kernel.counts_after()) {
        w.line(&format!("/* {l} */"));
    }
    let r = if restrict.is_empty() {
        String::new()
    } else {
        format!("{restrict} ")
    };
    let params: Vec<String> = kernel
        .params
        .iter()
        .map(|p| match p {
            Param::InputArray { name, .. } => format!("const double *{r}{name}"),
            Param::InputScalar { name } => format!("double {name}"),
            Param::Output { name, ty, .. } => match ty {
                ScalarType::F64 => format!("double *{r}{name}"),
                ScalarType::U32 => format!("uint32_t *{r}{name}"),
            },
        })
        .collect();
    let params = if params.is_empty() {
        "void".to_string()
    } else {
        params.join(", ")
    };
    w.line(&format!("static inline void {name}({params})"));
    w.line("{");
    w.push_indent(4);
    // Unused inputs would trip -Wunused-parameter.
    let used: Vec<bool> = {
        let mut u = vec![false; kernel.params.len()];
        for &id in &schedule {
            if let Node::Input(n) = g.node(id) {
                let arr = &g.inputs()[n as usize].array;
                if let Some(i) = kernel.params.iter().position(|p| p.name() == arr) {
                    u[i] = true;
                }
            }
        }
        u
    };
    for (p, u) in kernel.params.iter().zip(&used) {
        if !u && !matches!(p, Param::Output { .. }) {
            w.line(&format!("(void){};", p.name()));
        }
    }
    let mut temps = vec![u32::MAX; g.len()];
    let mut next = 0u32;
    for &id in &schedule {
        let node = g.node(id);
        if matches!(node, Node::Const(_) | Node::Input(_)) {
            continue;
        }
        let t = next;
        next += 1;
        temps[id.index()] = t;
        let o = |a: Id| operand(kernel, &temps, a);
        let expr = match node {
            Node::Add(a, b) => format!("{} + {}", o(a), o(b)),
            Node::Sub(a, b) => format!("{} - {}", o(a), o(b)),
            Node::Mul(a, b) => format!("{} * {}", o(a), o(b)),
            Node::Div(a, b) => format!("{} / {}", o(a), o(b)),
            Node::Neg(a) => format!("-{}", o(a)),
            Node::Sqrt(a) => format!("sqrt({})", o(a)),
            Node::Sin(a) => format!("sin({})", o(a)),
            Node::Cos(a) => format!("cos({})", o(a)),
            Node::Atan2(a, b) => format!("atan2({}, {})", o(a), o(b)),
            Node::Exp(a) => format!("exp({})", o(a)),
            Node::Ln(a) => format!("log({})", o(a)),
            Node::Abs(a) => format!("fabs({})", o(a)),
            Node::Max(a, b) => format!("fmax({}, {})", o(a), o(b)),
            Node::Min(a, b) => format!("fmin({}, {})", o(a), o(b)),
            // Comparisons go through an int so compilers emit setcc, not a branch.
            Node::Lt(a, b) => {
                w.line(&format!("const int c{t} = {} < {};", o(a), o(b)));
                format!("(double)c{t}")
            }
            Node::Le(a, b) => {
                w.line(&format!("const int c{t} = {} <= {};", o(a), o(b)));
                format!("(double)c{t}")
            }
            Node::Finite(a) => {
                w.line(&format!(
                    "const int c{t} = fabs({}) <= 1.7976931348623157e308;",
                    o(a)
                ));
                format!("(double)c{t}")
            }
            Node::Select(c, a, b) => format!("{select_fn}({}, {}, {})", o(c), o(a), o(b)),
            Node::Const(_) | Node::Input(_) => unreachable!(),
        };
        w.line(&format!("const double t{t} = {expr};"));
    }
    for p in &kernel.params {
        if let Param::Output { name, ty, values } = p {
            for (i, &v) in values.iter().enumerate() {
                let x = operand(kernel, &temps, v);
                match ty {
                    ScalarType::F64 => w.line(&format!("{name}[{i}] = {x};")),
                    ScalarType::U32 => w.line(&format!("{name}[{i}] = (uint32_t){x};")),
                }
            }
        }
    }
    w.pop_indent();
    w.line("}");
}

/// The header of DESIGN.md "C" for `spec`.
pub(crate) fn header(spec: &KernelSpec, prefix: &str) -> Result<String, CodegenError> {
    check_ident(prefix, "the prefix")?;
    spec.validate()?;
    let ik = ik_kernel(spec)?;
    let fk = fk_kernel(spec)?;
    let up = prefix.to_ascii_uppercase();
    let k = spec.k();
    let mut w = Writer::new();
    w.line("/*");
    for l in banner(spec) {
        w.line(&format!(" * {l}"));
    }
    w.line(" *");
    w.line(" * Closed-form inverse (ik) and forward (fk) kinematics of a 3C chain on the");
    w.line(" * hyper-state, straight-line code: no loops, no branches, no allocation.");
    w.line(" * Flat layouts (K = ORDER + 1 Taylor coefficients, each HMD number [re[0..K], du[0..K]]):");
    w.line(" *   target: 3 x 3 dual tensor, row major, 9 x 2K doubles;");
    w.line(" *   ik joints: 2 branches x 3 joints x 2K doubles, branch 0 the primary solution;");
    w.line(
        " *   status: one word per branch, bits REACHABLE 1, REGULAR 2, NONDEGENERATE 4, FINITE 8;",
    );
    w.line(
        " *   fk joints: 3 joints x 2K doubles (re: angle, du: translation along the joint line).",
    );
    if spec.axes == Axes::Runtime {
        w.line(" *   axes: 3 lines x [direction[3], moment[3]], base to tip (unit directions,");
        w.line(" *   moments orthogonal to them, u2 not parallel to u1 or u3: not checked here).");
    }
    w.line(" */");
    let guard = format!("{up}_HMD_H");
    w.line(&format!("#ifndef {guard}"));
    w.line(&format!("#define {guard}"));
    w.blank();
    w.line("#include <math.h>");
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
    let defs: Vec<(String, String)> = {
        let mut d = vec![
            ("ORDER".into(), spec.order.to_string()),
            ("K".into(), k.to_string()),
            ("TARGET_LEN".into(), (18 * k).to_string()),
            ("JOINTS_LEN".into(), (12 * k).to_string()),
            ("FK_JOINTS_LEN".into(), (6 * k).to_string()),
            ("STATUS_LEN".into(), "2".into()),
        ];
        if spec.axes == Axes::Runtime {
            d.push(("AXES_LEN".into(), "18".into()));
            use hmd_runtime::{AXES_U1_U2, AXES_U2_U3, AXES_UNIT};
            d.push(("AXES_UNIT".into(), format!("{AXES_UNIT}u")));
            d.push(("AXES_U1_U2".into(), format!("{AXES_U1_U2}u")));
            d.push(("AXES_U2_U3".into(), format!("{AXES_U2_U3}u")));
            d.push(("AXES_VALID".into(), format!("{}u", hmd_runtime::AXES_VALID)));
        }
        for (n, v) in [
            ("REACHABLE", "1u"),
            ("REGULAR", "2u"),
            ("NONDEGENERATE", "4u"),
            ("FINITE", "8u"),
            ("VALID", "15u"),
        ] {
            d.push((n.into(), v.into()));
        }
        d
    };
    for (n, v) in defs {
        w.line(&format!("#define {up}_{n} {v}"));
    }
    w.blank();
    w.line("#ifdef __cplusplus");
    w.line("extern \"C\" {");
    w.line("#endif");
    w.blank();
    w.line(
        "/* Inverse kinematics: both branches of every joint's hyper-state and their status. */",
    );
    write_fn(&mut w, &ik, &format!("{prefix}_ik"), &rm);
    w.blank();
    w.line("/* Forward kinematics: the target tensor of the joints' hyper-states. */");
    write_fn(&mut w, &fk, &format!("{prefix}_fk"), &rm);
    w.blank();
    if spec.axes == Axes::Runtime {
        w.line("/* Axis conditions of the Main Theorem for runtime axes: flags[0] is AXES_VALID when the");
        w.line(" * lines are unit lines and u2 is parallel to neither u1 nor u3 (call it once per calibration). */");
        write_fn(
            &mut w,
            &check_axes_kernel()?,
            &format!("{prefix}_check_axes"),
            &rm,
        );
        w.blank();
    }
    w.line("#ifdef __cplusplus");
    w.line("}");
    w.line("#endif");
    w.blank();
    w.line(&format!("#endif /* {guard} */"));
    Ok(w.finish())
}
