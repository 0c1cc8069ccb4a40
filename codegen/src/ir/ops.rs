//! The IR's operation set, declared once (in the manner of egg's `define_language!`): each
//! row gives the variant and its operands, the s-expression head, the counting category,
//! the `f64` evaluation (used by constant folding and [`Kernel::eval`](crate::Kernel::eval))
//! and the C and Rust spellings. [`Node`], its operand walk, its text form, its evaluation
//! and both emitters are generated from or walk this table; only the algebraic identities
//! of [`Graph::add`](super::Graph::add) are written by hand.

use super::{Id, OpKind};

/// How an emitter spells an operation; `$0`, `$1`, `$2` stand for the operands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spelling {
    /// An expression of the operands' type (`$0 + $1`, `sqrt($0)`).
    Value(&'static str),
    /// A comparison whose truth value is the result, `1` or `0`: C computes it as an `int`
    /// (a `setcc`, not a branch), Rust as a `bool`, each converted to a double.
    Flag(&'static str),
    /// `$1` where `$0 != 0`, else `$2`, as a bit mask (each emitter has its own form).
    Select,
}

/// The static description of one operation (one row of the table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OpInfo {
    /// The s-expression head (`+`, `sqrt`, ...).
    pub head: &'static str,
    /// Number of operands.
    pub arity: usize,
    /// Counting category.
    pub kind: OpKind,
    /// C99 spelling.
    pub c: Spelling,
    /// Rust spelling.
    pub rust: Spelling,
}

/// `1.0` for true, `0.0` for false: the value of a comparison.
fn flag(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// The type of an operand in the generated enum (`Id` for every operand name).
macro_rules! operand_ty {
    ($x:ident) => {
        Id
    };
}

macro_rules! define_ops {
    ($(
        $(#[$doc:meta])*
        $var:ident($($arg:ident),+) = $head:literal, $kind:ident,
            eval: $eval:expr, c: $c:expr, rust: $rust:expr;
    )*) => {
        /// One scalar operation. Constants are stored as `f64` bits so nodes hash exactly.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Node {
            /// A constant (`f64::to_bits`; NaN canonicalized).
            Const(u64),
            /// The `n`-th input scalar of the graph (see [`Graph::inputs`](super::Graph::inputs)).
            Input(u32),
            $( $(#[$doc])* $var($(operand_ty!($arg)),+), )*
        }

        /// Every operation of the table, in declaration order.
        pub const OPS: &[OpInfo] = &[$(
            OpInfo {
                head: $head,
                arity: [$(stringify!($arg)),+].len(),
                kind: OpKind::$kind,
                c: $c,
                rust: $rust,
            },
        )*];

        impl Node {
            /// The table row of this operation (`None` for constants and inputs).
            pub fn info(&self) -> Option<&'static OpInfo> {
                let mut i = 0usize;
                $(
                    if let Node::$var(..) = self {
                        return Some(&OPS[i]);
                    }
                    i += 1;
                )*
                let _ = i;
                None
            }

            /// The operands, in order.
            pub fn args(&self) -> impl Iterator<Item = Id> {
                let mut out = [Id(0); 3];
                let n = match *self {
                    Node::Const(_) | Node::Input(_) => 0,
                    $(Node::$var($($arg),+) => {
                        let v = [$($arg),+];
                        out[..v.len()].copy_from_slice(&v);
                        v.len()
                    })*
                };
                out.into_iter().take(n)
            }

            /// The operation with head `head` on `args` (the text form), `None` for an
            /// unknown head, `Some(Err(arity))` for a wrong number of operands.
            pub fn from_head(head: &str, args: &[Id]) -> Option<Result<Node, usize>> {
                match head {
                    $($head => {
                        let arity = [$(stringify!($arg)),+].len();
                        if args.len() != arity {
                            return Some(Err(arity));
                        }
                        let mut it = args.iter().copied();
                        $(let $arg = it.next().expect("arity checked");)+
                        Some(Ok(Node::$var($($arg),+)))
                    })*
                    _ => None,
                }
            }

            /// The `f64` value of this operation given the value of each operand, with the
            /// runtime's semantics; `None` for constants and inputs.
            pub fn eval(&self, value: impl Fn(Id) -> f64) -> Option<f64> {
                match *self {
                    Node::Const(_) | Node::Input(_) => None,
                    $(Node::$var($($arg),+) => {
                        $(let $arg = value($arg);)+
                        Some($eval)
                    })*
                }
            }
        }
    };
}

define_ops! {
    /// `a + b`.
    Add(a, b) = "+", Add, eval: a + b, c: Spelling::Value("$0 + $1"), rust: Spelling::Value("$0 + $1");
    /// `a - b`.
    Sub(a, b) = "-", Sub, eval: a - b, c: Spelling::Value("$0 - $1"), rust: Spelling::Value("$0 - $1");
    /// `a * b`.
    Mul(a, b) = "*", Mul, eval: a * b, c: Spelling::Value("$0 * $1"), rust: Spelling::Value("$0 * $1");
    /// `a / b`.
    Div(a, b) = "/", Div, eval: a / b, c: Spelling::Value("$0 / $1"), rust: Spelling::Value("$0 / $1");
    /// `-a`.
    Neg(a) = "neg", Neg, eval: -a, c: Spelling::Value("-$0"), rust: Spelling::Value("-$0");
    /// `sqrt(a)`.
    Sqrt(a) = "sqrt", Sqrt, eval: a.sqrt(), c: Spelling::Value("sqrt($0)"), rust: Spelling::Value("f64::sqrt($0)");
    /// `sin(a)`.
    Sin(a) = "sin", Sin, eval: a.sin(), c: Spelling::Value("sin($0)"), rust: Spelling::Value("f64::sin($0)");
    /// `cos(a)`.
    Cos(a) = "cos", Cos, eval: a.cos(), c: Spelling::Value("cos($0)"), rust: Spelling::Value("f64::cos($0)");
    /// `atan2(y, x)`.
    Atan2(y, x) = "atan2", Atan2, eval: y.atan2(x), c: Spelling::Value("atan2($0, $1)"), rust: Spelling::Value("f64::atan2($0, $1)");
    /// `exp(a)`.
    Exp(a) = "exp", Exp, eval: a.exp(), c: Spelling::Value("exp($0)"), rust: Spelling::Value("f64::exp($0)");
    /// `ln(a)`.
    Ln(a) = "ln", Ln, eval: a.ln(), c: Spelling::Value("log($0)"), rust: Spelling::Value("f64::ln($0)");
    /// `|a|`.
    Abs(a) = "abs", Abs, eval: a.abs(), c: Spelling::Value("fabs($0)"), rust: Spelling::Value("f64::abs($0)");
    /// `max(a, b)` (IEEE maxNum: a NaN operand yields the other one, like `f64::max`).
    Max(a, b) = "max", MinMax, eval: a.max(b), c: Spelling::Value("fmax($0, $1)"), rust: Spelling::Value("f64::max($0, $1)");
    /// `min(a, b)` (IEEE minNum).
    Min(a, b) = "min", MinMax, eval: a.min(b), c: Spelling::Value("fmin($0, $1)"), rust: Spelling::Value("f64::min($0, $1)");
    /// `1` if `a < b`, else `0`.
    Lt(a, b) = "<", Cmp, eval: flag(a < b), c: Spelling::Flag("$0 < $1"), rust: Spelling::Flag("$0 < $1");
    /// `1` if `a <= b`, else `0`.
    Le(a, b) = "<=", Cmp, eval: flag(a <= b), c: Spelling::Flag("$0 <= $1"), rust: Spelling::Flag("$0 <= $1");
    /// `1` if `a` is neither infinite nor NaN, else `0`.
    Finite(a) = "finite", Cmp, eval: flag(a.is_finite()),
        c: Spelling::Flag("fabs($0) <= 1.7976931348623157e308"),
        rust: Spelling::Flag("f64::abs($0) <= f64::MAX");
    /// `a` where `c != 0`, else `b` (compiled to a bit mask, never a branch).
    Select(c, a, b) = "select", Select, eval: if c != 0.0 { a } else { b }, c: Spelling::Select, rust: Spelling::Select;
}

/// Fills a spelling template: `$i` becomes `operands[i]`.
pub fn fill(template: &str, operands: &[String]) -> String {
    let mut out = String::with_capacity(template.len() + 16);
    let mut chars = template.chars().peekable();
    while let Some(ch) = chars.next() {
        match (ch, chars.peek().and_then(|d| d.to_digit(10))) {
            ('$', Some(i)) => {
                chars.next();
                out.push_str(&operands[i as usize]);
            }
            _ => out.push(ch),
        }
    }
    out
}

/// The C functions of the table and their single-precision names (C99 `<math.h>`).
const C_F32_FUNCTIONS: &[(&str, &str)] = &[
    ("sqrt(", "sqrtf("),
    ("sin(", "sinf("),
    ("cos(", "cosf("),
    ("atan2(", "atan2f("),
    ("exp(", "expf("),
    ("log(", "logf("),
    ("fabs(", "fabsf("),
    ("fmax(", "fmaxf("),
    ("fmin(", "fminf("),
];

/// A C spelling of the table for single precision (`float` operands): the `f`-suffixed
/// functions and `FLT_MAX` as the finiteness bound. Every function name of the table is
/// listed (a test checks that none is left in double precision).
pub fn c_f32(template: &str) -> String {
    let mut out = String::with_capacity(template.len() + 4);
    let mut rest = template;
    'outer: while !rest.is_empty() {
        // A function name starts at the beginning or after a non-identifier character.
        let at_word = out
            .chars()
            .last()
            .is_none_or(|c| !(c.is_ascii_alphanumeric() || c == '_'));
        if at_word {
            for (d, f) in C_F32_FUNCTIONS {
                if let Some(r) = rest.strip_prefix(d) {
                    out.push_str(f);
                    rest = r;
                    continue 'outer;
                }
            }
        }
        let c = rest.chars().next().expect("non-empty");
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out.replace("1.7976931348623157e308", "3.40282347e+38F")
}

/// A Rust spelling of the table for `f32` operands (`f64::sqrt` -> `f32::sqrt`, `f64::MAX`
/// -> `f32::MAX`).
pub fn rust_f32(template: &str) -> String {
    template.replace("f64::", "f32::")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_spellings_leave_no_double_function() {
        for op in OPS {
            for s in [op.c, op.rust] {
                let (Spelling::Value(t) | Spelling::Flag(t)) = s else {
                    continue;
                };
                let c = c_f32(t);
                for (d, _) in C_F32_FUNCTIONS {
                    assert!(!c.contains(d), "{c} keeps {d}");
                }
                assert!(!c.contains("e308"), "{c}");
                assert!(!rust_f32(t).contains("f64"), "{}", rust_f32(t));
            }
        }
        assert_eq!(c_f32("atan2($0, $1)"), "atan2f($0, $1)");
        assert_eq!(
            c_f32("fabs($0) <= 1.7976931348623157e308"),
            "fabsf($0) <= 3.40282347e+38F"
        );
    }
}
