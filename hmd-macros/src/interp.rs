//! The kernel expression language, interpreted at expansion time over any
//! `T: hmd_runtime::Real` (the symbolic scalar of `hmd-codegen` when expanding, `f64` in
//! tests) by calling the runtime's own generic methods, so the traced code is the
//! runtime's code.
//!
//! Language: `let` bindings (names and tuples of names), `+ - * /`, unary `-`,
//! calls `f(x, ..)` and method calls `x.f(..)` of the functions in [`FUNCTIONS`],
//! number literals, `v[i]` / `t[i][j]` with literal indices, tuples and `.0` fields.

use crate::errors::Errors;
use crate::parse::Ty;
use hmd_runtime::{DualTensor, DualVector, Hmd, Line, Real};
use proc_macro2::TokenStream;
use quote::ToTokens;
use syn::{BinOp, Expr, Lit, Pat, Stmt, UnOp};

/// A value of the language.
#[derive(Clone, Debug)]
pub enum Value<T, const K: usize> {
    /// A plain scalar (`f64` parameter or literal).
    Real(T),
    /// An HMD number.
    Hmd(Hmd<T, K>),
    /// A dual vector.
    Vector(DualVector<T, K>),
    /// A dual tensor.
    Tensor(DualTensor<T, K>),
    /// A line (joint axis).
    Line(Line<T>),
    /// A tuple.
    Tuple(Vec<Value<T, K>>),
    /// The result of an expression that had an error (already reported).
    Poison,
}

impl<T: Real, const K: usize> Value<T, K> {
    /// The language type, `None` for a poisoned value.
    pub fn ty(&self) -> Option<Ty> {
        Some(match self {
            Value::Real(_) => Ty::Real,
            Value::Hmd(_) => Ty::Hmd,
            Value::Vector(_) => Ty::Vector,
            Value::Tensor(_) => Ty::Tensor,
            Value::Line(_) => Ty::Line,
            Value::Tuple(items) => {
                Ty::Tuple(items.iter().map(|v| v.ty()).collect::<Option<Vec<_>>>()?)
            }
            Value::Poison => return None,
        })
    }

    /// A value of type `ty` whose scalars are drawn from `input`, in the flat layout
    /// of DESIGN.md (HMD `[re, du]`, vectors and tensors row major, a line
    /// `[direction, moment]`).
    pub fn from_inputs(ty: &Ty, input: &mut impl FnMut() -> T) -> Self {
        let hmd = |input: &mut dyn FnMut() -> T| {
            let re: [T; K] = core::array::from_fn(|_| input());
            let du: [T; K] = core::array::from_fn(|_| input());
            Hmd::from_coefficients(re, du)
        };
        match ty {
            Ty::Real => Value::Real(input()),
            Ty::Hmd => Value::Hmd(hmd(input)),
            Ty::Vector => Value::Vector(DualVector(core::array::from_fn(|_| hmd(input)))),
            Ty::Tensor => Value::Tensor(DualTensor(core::array::from_fn(|_| {
                core::array::from_fn(|_| hmd(input))
            }))),
            Ty::Line => {
                let d: [T; 3] = core::array::from_fn(|_| input());
                let m: [T; 3] = core::array::from_fn(|_| input());
                Value::Line(Line::new_unchecked(d, m))
            }
            Ty::Tuple(items) => Value::Tuple(
                items
                    .iter()
                    .map(|t| Value::from_inputs(t, &mut *input))
                    .collect(),
            ),
        }
    }

    /// Appends the scalars of this value to `out` in the flat layout.
    pub fn flatten(&self, out: &mut Vec<T>) {
        let hmd = |h: &Hmd<T, K>, out: &mut Vec<T>| {
            out.extend_from_slice(&h.re.c);
            out.extend_from_slice(&h.du.c);
        };
        match self {
            Value::Real(x) => out.push(*x),
            Value::Hmd(h) => hmd(h, out),
            Value::Vector(v) => v.0.iter().for_each(|h| hmd(h, out)),
            Value::Tensor(t) => t.0.iter().flatten().for_each(|h| hmd(h, out)),
            Value::Line(l) => {
                out.extend_from_slice(&l.direction());
                out.extend_from_slice(&l.moment());
            }
            Value::Tuple(items) => items.iter().for_each(|v| v.flatten(out)),
            Value::Poison => {}
        }
    }
}

/// Number of scalars of a value of type `ty` at `K` coefficients.
pub fn scalar_count(ty: &Ty, k: usize) -> usize {
    match ty {
        Ty::Real => 1,
        Ty::Hmd => 2 * k,
        Ty::Vector => 6 * k,
        Ty::Tensor => 18 * k,
        Ty::Line => 6,
        Ty::Tuple(items) => items.iter().map(|t| scalar_count(t, k)).sum(),
    }
}

/// What an argument position accepts.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum P {
    /// `f64`.
    R,
    /// `Hmd`.
    H,
    /// `Hmd` or `f64` (promoted to a constant HMD number).
    Hr,
    /// `DualVector`.
    V,
    /// `DualTensor`.
    T,
    /// `Line`.
    L,
    /// An integer literal.
    I,
}

impl P {
    fn name(self) -> &'static str {
        match self {
            P::R => "f64",
            P::H => "Hmd",
            P::Hr => "Hmd",
            P::V => "DualVector",
            P::T => "DualTensor",
            P::L => "Line",
            P::I => "integer literal",
        }
    }

    fn accepts(self, ty: &Ty) -> bool {
        matches!(
            (self, ty),
            (P::R, Ty::Real)
                | (P::H, Ty::Hmd)
                | (P::Hr, Ty::Hmd | Ty::Real)
                | (P::V, Ty::Vector)
                | (P::T, Ty::Tensor)
                | (P::L, Ty::Line)
        )
    }
}

use P::{Hr, H, I, L, R, T as Tn, V};

/// The functions of the kernel language: name, accepted signatures, usage.
/// Every one is callable as `f(x, y)` or as a method `x.f(y)`.
pub const FUNCTIONS: &[(&str, &[&[P]], &str)] = &[
    ("sin", &[&[R], &[H]], "sin(x)"),
    ("cos", &[&[R], &[H]], "cos(x)"),
    ("tan", &[&[R], &[H]], "tan(x)"),
    ("sin_cos", &[&[R], &[H]], "sin_cos(x) -> (sin x, cos x)"),
    ("sqrt", &[&[R], &[H]], "sqrt(x)"),
    ("exp", &[&[R], &[H]], "exp(x)"),
    ("ln", &[&[R], &[H]], "ln(x)"),
    ("atan", &[&[R], &[H]], "atan(x)"),
    ("atan2", &[&[R, R], &[Hr, Hr]], "atan2(y, x)"),
    ("recip", &[&[R], &[H]], "recip(x) = 1 / x"),
    (
        "powi",
        &[&[R, I], &[H, I]],
        "powi(x, n) with an integer literal n",
    ),
    ("abs", &[&[R]], "abs(x: f64)"),
    ("min", &[&[R, R]], "min(a: f64, b: f64)"),
    ("max", &[&[R, R]], "max(a: f64, b: f64)"),
    ("real", &[&[H]], "real(x: Hmd) -> f64, the value re[0]"),
    (
        "hmd",
        &[&[R, R]],
        "hmd(re: f64, du: f64) -> Hmd, the dual constant re + eps0 du",
    ),
    ("dot", &[&[V, V], &[L, V]], "dot(a, b)"),
    ("cross", &[&[V, V], &[L, V]], "cross(a, b)"),
    ("triple", &[&[V, V, V]], "triple(a, b, c) = a . (b x c)"),
    ("outer", &[&[V, V]], "outer(a, b) -> DualTensor"),
    ("skew", &[&[V]], "skew(v) -> DualTensor, (v x)"),
    ("norm", &[&[V]], "norm(v) = sqrt(v . v)"),
    ("transpose", &[&[Tn]], "transpose(t)"),
    ("vector", &[&[Hr, Hr, Hr]], "vector(x, y, z) -> DualVector"),
    (
        "tensor",
        &[&[V, V, V]],
        "tensor(row0, row1, row2) -> DualTensor",
    ),
    ("identity", &[&[]], "identity() -> DualTensor"),
    (
        "screw",
        &[&[L, Hr]],
        "screw(line, angle) -> DualTensor, exp(angle (u x)) (Eq. 17)",
    ),
    ("image", &[&[L, Tn]], "image(line, t) -> DualVector, t u"),
    ("to_vector", &[&[L]], "to_vector(line) -> DualVector"),
    ("scale", &[&[H, R], &[V, Hr], &[Tn, Hr]], "scale(x, s)"),
    ("mul_hmd", &[&[H, H]], "mul_hmd(a, b) = a * b"),
    ("div_hmd", &[&[H, H]], "div_hmd(a, b) = a / b"),
    ("mul_tensor", &[&[Tn, Tn]], "mul_tensor(a, b) = a * b"),
    ("mul_vector", &[&[Tn, V]], "mul_vector(t, v) = t * v"),
];

/// Every function name, for messages.
fn function_names() -> String {
    FUNCTIONS.iter().map(|f| f.0).collect::<Vec<_>>().join(", ")
}

const LANGUAGE: &str =
    "a kernel body is straight-line code: `let` bindings, `+ - * /`, unary `-`, \
    calls of kernel functions (`sin(x)` or `x.sin()`), number literals, `v[i]` and `t[i][j]` \
    with literal indices, and a tuple `(a, b)` as result";

/// The interpreter: scopes of bindings and the error accumulator.
pub struct Interp<'e, T, const K: usize> {
    scopes: Vec<Vec<(String, Value<T, K>)>>,
    errors: &'e mut Errors,
}

impl<'e, T: Real, const K: usize> Interp<'e, T, K> {
    /// A fresh interpreter reporting into `errors`.
    pub fn new(errors: &'e mut Errors) -> Self {
        Interp {
            scopes: vec![Vec::new()],
            errors,
        }
    }

    /// Binds a name in the current scope (parameters, `let`).
    pub fn bind(&mut self, name: String, value: Value<T, K>) {
        self.scopes
            .last_mut()
            .expect("the interpreter always has a scope")
            .push((name, value));
    }

    fn lookup(&self, name: &str) -> Option<&Value<T, K>> {
        self.scopes
            .iter()
            .rev()
            .flat_map(|s| s.iter().rev())
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
    }

    fn error<S: ToTokens>(&mut self, tokens: S, message: impl core::fmt::Display) -> Value<T, K> {
        self.errors.spanned(tokens, message);
        Value::Poison
    }

    /// Evaluates a block: statements, then the tail expression as its value.
    pub fn block(&mut self, block: &syn::Block) -> Value<T, K> {
        self.scopes.push(Vec::new());
        let mut result = None;
        let n = block.stmts.len();
        for (i, stmt) in block.stmts.iter().enumerate() {
            match stmt {
                Stmt::Local(local) => self.local(local),
                Stmt::Expr(e, None) if i + 1 == n => result = Some(self.expr(e)),
                Stmt::Expr(e, semi) => {
                    let before = self.errors.count();
                    let _ = self.expr(e);
                    if self.errors.count() == before {
                        let msg = if semi.is_some() && i + 1 == n {
                            "this is the body's final expression: remove the `;` so that \
                             it is the kernel's result"
                        } else {
                            "this statement has no effect: bind the value with `let`, \
                             or make it the body's final expression"
                        };
                        self.errors.spanned(stmt, msg);
                    }
                    if i + 1 == n {
                        result = Some(Value::Poison);
                    }
                }
                Stmt::Item(item) => {
                    self.errors.spanned(
                        item,
                        format!("items (fn, struct, use, ...) are not allowed here: {LANGUAGE}"),
                    );
                }
                Stmt::Macro(m) => {
                    self.errors.spanned(
                        &m.mac,
                        format!("macros are not expanded inside a kernel body: {LANGUAGE}"),
                    );
                }
            }
        }
        self.scopes.pop();
        match result {
            Some(v) => v,
            None => {
                self.errors.at(
                    block.brace_token.span.close(),
                    "the body must end with the kernel's result, an expression without `;`",
                );
                Value::Poison
            }
        }
    }

    fn local(&mut self, local: &syn::Local) {
        let Some(init) = &local.init else {
            self.errors.spanned(
                local,
                "a `let` binding needs a value: `let x = ...;` (bindings are immutable)",
            );
            return;
        };
        if let Some((_, diverge)) = &init.diverge {
            self.errors.spanned(
                diverge,
                "`let ... else` is not allowed: kernels do not branch",
            );
        }
        let value = self.expr(&init.expr);
        self.pattern(&local.pat, value);
    }

    fn pattern(&mut self, pat: &Pat, value: Value<T, K>) {
        match pat {
            Pat::Ident(pi) if pi.by_ref.is_none() && pi.subpat.is_none() => {
                if let Some(m) = &pi.mutability {
                    self.errors.spanned(
                        m,
                        "bindings are immutable in a kernel: remove `mut` and bind a new \
                         name with `let`",
                    );
                }
                self.bind(pi.ident.to_string(), value);
            }
            Pat::Wild(_) => {}
            Pat::Type(pt) => {
                let mut local = Errors::default();
                let declared = crate::parse::ty(&pt.ty, K, true, &mut local);
                let failed = !local.is_empty();
                if failed {
                    self.errors.push(local.finish().unwrap_err());
                }
                let value = match (declared, value.ty()) {
                    (Some(d), Some(v)) if d != v => {
                        self.errors.spanned(
                            &pt.ty,
                            format!("type mismatch: the value is `{v}`, not `{d}`"),
                        );
                        Value::Poison
                    }
                    _ => value,
                };
                self.pattern(&pt.pat, value);
            }
            Pat::Tuple(pt) => match value {
                Value::Tuple(items) if items.len() == pt.elems.len() => {
                    for (p, v) in pt.elems.iter().zip(items) {
                        self.pattern(p, v);
                    }
                }
                Value::Poison => {
                    for p in &pt.elems {
                        self.pattern(p, Value::Poison);
                    }
                }
                other => {
                    let found = other.ty().map(|t| t.to_string()).unwrap_or_default();
                    self.errors.spanned(
                        pt,
                        format!(
                            "this pattern takes a tuple of {} values, the value is `{found}`",
                            pt.elems.len()
                        ),
                    );
                    for p in &pt.elems {
                        self.pattern(p, Value::Poison);
                    }
                }
            },
            Pat::Paren(pp) => self.pattern(&pp.pat, value),
            _ => {
                self.errors.spanned(
                    pat,
                    "a `let` binds a name `x` or a tuple of names `(s, c)`; other patterns \
                     are not supported in a kernel",
                );
            }
        }
    }

    /// Evaluates an expression.
    pub fn expr(&mut self, e: &Expr) -> Value<T, K> {
        match e {
            Expr::Lit(l) => match &l.lit {
                Lit::Float(f) => match f.base10_parse::<f64>() {
                    Ok(x) => Value::Real(T::from_f64(x)),
                    Err(err) => {
                        self.errors.push(err);
                        Value::Poison
                    }
                },
                Lit::Int(i) => match i.base10_parse::<f64>() {
                    Ok(x) => Value::Real(T::from_f64(x)),
                    Err(err) => {
                        self.errors.push(err);
                        Value::Poison
                    }
                },
                _ => self.error(
                    e,
                    "only number literals such as `2.0` or `3` are values of the kernel \
                     language",
                ),
            },
            Expr::Path(p) => {
                if p.qself.is_none() && p.path.segments.len() == 1 {
                    let name = p.path.segments[0].ident.to_string();
                    if let Some(v) = self.lookup(&name) {
                        return v.clone();
                    }
                    if let Some(x) = named_constant(&name) {
                        return Value::Real(T::from_f64(x));
                    }
                    return self.error(
                        e,
                        format!(
                            "unknown name `{name}`: a kernel sees only its parameters, its \
                             `let` bindings and the constants PI, TAU, E"
                        ),
                    );
                }
                let last = p.path.segments.last().map(|s| s.ident.to_string());
                let is_consts = p.path.segments.len() >= 2
                    && p.path.segments[p.path.segments.len() - 2].ident == "consts";
                match last.as_deref().and_then(named_constant) {
                    Some(x) if is_consts => Value::Real(T::from_f64(x)),
                    _ => self.error(
                        e,
                        "paths are not values of the kernel language; use a parameter, a \
                         `let` binding, or `std::f64::consts::PI`-style constants",
                    ),
                }
            }
            Expr::Paren(p) => self.expr(&p.expr),
            Expr::Group(g) => self.expr(&g.expr),
            Expr::Reference(r) => {
                if let Some(m) = &r.mutability {
                    return self.error(m, "values are immutable in a kernel: use `&x` or `x`");
                }
                self.expr(&r.expr)
            }
            Expr::Unary(u) => {
                let v = self.expr(&u.expr);
                match (&u.op, v) {
                    (UnOp::Neg(_), v) => self.neg(e, v),
                    (UnOp::Deref(_), v) => v,
                    (UnOp::Not(_), _) => self.error(
                        e,
                        "`!` is not in the kernel language: it has no booleans; \
                         operators are `+ - * /` and unary `-`",
                    ),
                    (_, _) => self.error(e, LANGUAGE),
                }
            }
            Expr::Binary(b) => self.binary(b),
            Expr::Call(call) => {
                let name = match &*call.func {
                    Expr::Path(p) if p.qself.is_none() && p.path.segments.len() == 1 => {
                        p.path.segments[0].ident.to_string()
                    }
                    _ => {
                        return self.error(
                            &call.func,
                            "call kernel functions by their plain name, e.g. `sin(x)`, \
                             or as methods, e.g. `x.sin()`",
                        )
                    }
                };
                if let Some(v) = self.lookup(&name) {
                    // A binding called like a function (e.g. a closure, already reported).
                    if matches!(v, Value::Poison) {
                        return Value::Poison;
                    }
                    return self.error(
                        &call.func,
                        format!("`{name}` is a value, not a function: kernels have no closures"),
                    );
                }
                let args: Vec<&Expr> = call.args.iter().collect();
                self.call(&name, call.func.to_token_stream(), e, &args)
            }
            Expr::MethodCall(mc) => {
                if let Some(tf) = &mc.turbofish {
                    return self.error(tf, "kernel functions take no type parameters");
                }
                let mut args: Vec<&Expr> = vec![&mc.receiver];
                args.extend(mc.args.iter());
                self.call(
                    &mc.method.to_string(),
                    mc.method.to_token_stream(),
                    e,
                    &args,
                )
            }
            Expr::Tuple(t) => {
                let items: Vec<Value<T, K>> = t.elems.iter().map(|x| self.expr(x)).collect();
                if items.iter().any(|v| matches!(v, Value::Poison)) {
                    Value::Poison
                } else {
                    Value::Tuple(items)
                }
            }
            Expr::Index(ix) => self.index(ix),
            Expr::Field(f) => {
                let v = self.expr(&f.base);
                match (&f.member, v) {
                    (syn::Member::Unnamed(i), Value::Tuple(items))
                        if (i.index as usize) < items.len() =>
                    {
                        items[i.index as usize].clone()
                    }
                    (_, Value::Poison) => Value::Poison,
                    (_, v) => {
                        let ty = v.ty().map(|t| t.to_string()).unwrap_or_default();
                        self.error(
                            &f.member,
                            format!(
                                "no such field on a `{ty}`: fields `.0`, `.1`, ... select \
                                 tuple items; use `real(x)` for the value of an HMD \
                                 number, `v[i]` for a component"
                            ),
                        )
                    }
                }
            }
            Expr::Block(b) if b.label.is_none() => self.block(&b.block),
            Expr::If(i) => self.error(
                i.if_token,
                "`if` is not allowed in a kernel: the generated code is branch-free \
                 straight-line arithmetic; compute every value you need and return them, \
                 and choose between them in ordinary Rust around the kernel call",
            ),
            Expr::Match(m) => self.error(
                m.match_token,
                "`match` is not allowed in a kernel: the generated code is branch-free \
                 straight-line arithmetic; choose between results in ordinary Rust around \
                 the kernel call",
            ),
            Expr::ForLoop(f) => self.error(
                f.for_token,
                "`for` loops are not allowed in a kernel: the body is unrolled \
                 straight-line code; write the steps out with `let`, or call the kernel in \
                 a loop from ordinary Rust",
            ),
            Expr::While(w) => self.error(
                w.while_token,
                "`while` loops are not allowed in a kernel: the body is unrolled \
                 straight-line code; write the steps out with `let`, or call the kernel in \
                 a loop from ordinary Rust",
            ),
            Expr::Loop(l) => self.error(
                l.loop_token,
                "`loop` is not allowed in a kernel: the body is unrolled straight-line \
                 code; write the steps out with `let`, or call the kernel in a loop from \
                 ordinary Rust",
            ),
            Expr::Closure(c) => self.error(
                c,
                "closures are not allowed in a kernel: write the expression inline or bind \
                 intermediate values with `let`",
            ),
            Expr::Assign(a) => self.error(
                a,
                "assignment is not allowed in a kernel: bindings are immutable, bind a new \
                 value with `let`",
            ),
            Expr::Return(r) => self.error(
                r.return_token,
                "`return` is not allowed in a kernel: the result is the body's final \
                 expression",
            ),
            Expr::Macro(m) => self.error(
                &m.mac,
                format!("macros are not expanded inside a kernel body: {LANGUAGE}"),
            ),
            Expr::Cast(c) => self.error(
                c,
                "`as` casts are not allowed in a kernel: plain numbers are already `f64`; \
                 use `hmd(re, du)` to make an HMD constant",
            ),
            Expr::Array(a) => self.error(
                a,
                "arrays are not values of the kernel language: build a dual vector with \
                 `vector(x, y, z)` or a tensor with `tensor(row0, row1, row2)`",
            ),
            Expr::Struct(s) => self.error(
                s,
                "struct literals are not allowed in a kernel: build values with `vector`, \
                 `tensor`, `hmd`, `identity`",
            ),
            _ => self.error(e, LANGUAGE),
        }
    }

    fn neg(&mut self, e: &Expr, v: Value<T, K>) -> Value<T, K> {
        match v {
            Value::Real(x) => Value::Real(-x),
            Value::Hmd(h) => Value::Hmd(-h),
            Value::Vector(v) => Value::Vector(DualVector(v.0.map(|x| -x))),
            Value::Tensor(t) => Value::Tensor(DualTensor(t.0.map(|r| r.map(|x| -x)))),
            Value::Poison => Value::Poison,
            other => {
                let ty = other.ty().map(|t| t.to_string()).unwrap_or_default();
                self.error(
                    e,
                    format!(
                        "cannot negate a `{ty}`: unary `-` applies to f64, Hmd, DualVector \
                         and DualTensor"
                    ),
                )
            }
        }
    }

    fn binary(&mut self, b: &syn::ExprBinary) -> Value<T, K> {
        let op = match b.op {
            BinOp::Add(_) => '+',
            BinOp::Sub(_) => '-',
            BinOp::Mul(_) => '*',
            BinOp::Div(_) => '/',
            BinOp::Lt(_)
            | BinOp::Le(_)
            | BinOp::Gt(_)
            | BinOp::Ge(_)
            | BinOp::Eq(_)
            | BinOp::Ne(_)
            | BinOp::And(_)
            | BinOp::Or(_) => {
                return self.error(
                    b.op,
                    "comparisons and logic are not allowed in a kernel: it cannot branch on \
                     data; return the values and compare them in ordinary Rust",
                )
            }
            BinOp::AddAssign(_)
            | BinOp::SubAssign(_)
            | BinOp::MulAssign(_)
            | BinOp::DivAssign(_) => {
                return self.error(
                    b.op,
                    "compound assignment is not allowed in a kernel: bindings are \
                     immutable, bind a new value with `let`",
                )
            }
            _ => {
                return self.error(
                    b.op,
                    "this operator is not in the kernel language: operators are `+ - * /` \
                     and unary `-`",
                )
            }
        };
        let l = self.expr(&b.left);
        let r = self.expr(&b.right);
        use Value as W;
        let c = |x: T| Hmd::<T, K>::constant(x);
        match (op, l, r) {
            (_, W::Poison, _) | (_, _, W::Poison) => W::Poison,
            ('+', W::Real(a), W::Real(x)) => W::Real(a + x),
            ('-', W::Real(a), W::Real(x)) => W::Real(a - x),
            ('*', W::Real(a), W::Real(x)) => W::Real(a * x),
            ('/', W::Real(a), W::Real(x)) => W::Real(a / x),
            ('*', W::Hmd(a), W::Real(x)) => W::Hmd(a.scale(x)),
            ('*', W::Real(x), W::Hmd(a)) => W::Hmd(a.scale(x)),
            (op, a @ (W::Hmd(_) | W::Real(_)), x @ (W::Hmd(_) | W::Real(_))) => {
                let a = as_hmd(&a).expect("Hmd or f64");
                let x = as_hmd(&x).expect("Hmd or f64");
                W::Hmd(match op {
                    '+' => a + x,
                    '-' => a - x,
                    '*' => a * x,
                    _ => a / x,
                })
            }
            ('+', W::Vector(a), W::Vector(x)) => W::Vector(a.add(&x)),
            ('-', W::Vector(a), W::Vector(x)) => W::Vector(a.sub(&x)),
            ('*', W::Vector(v), W::Real(s)) | ('*', W::Real(s), W::Vector(v)) => {
                W::Vector(v.scale(&c(s)))
            }
            ('*', W::Vector(v), W::Hmd(s)) | ('*', W::Hmd(s), W::Vector(v)) => {
                W::Vector(v.scale(&s))
            }
            ('/', W::Vector(v), W::Hmd(s)) => W::Vector(v.scale(&s.recip())),
            ('/', W::Vector(v), W::Real(s)) => W::Vector(v.scale(&c(s).recip())),
            ('+', W::Tensor(a), W::Tensor(x)) => W::Tensor(a.add(&x)),
            ('-', W::Tensor(a), W::Tensor(x)) => W::Tensor(a.sub(&x)),
            ('*', W::Tensor(a), W::Tensor(x)) => W::Tensor(a.mul_tensor(&x)),
            ('*', W::Tensor(a), W::Vector(v)) => W::Vector(a.mul_vector(&v)),
            ('*', W::Tensor(t), W::Real(s)) | ('*', W::Real(s), W::Tensor(t)) => {
                W::Tensor(t.scale(&c(s)))
            }
            ('*', W::Tensor(t), W::Hmd(s)) | ('*', W::Hmd(s), W::Tensor(t)) => {
                W::Tensor(t.scale(&s))
            }
            ('/', W::Tensor(t), W::Hmd(s)) => W::Tensor(t.scale(&s.recip())),
            ('/', W::Tensor(t), W::Real(s)) => W::Tensor(t.scale(&c(s).recip())),
            ('*', W::Vector(_), W::Vector(_)) => self.error(
                b,
                "`*` of two DualVectors is ambiguous: use `dot(a, b)`, `cross(a, b)` or \
                 `outer(a, b)`",
            ),
            ('*', W::Vector(_), W::Tensor(_)) => self.error(
                b,
                "a DualVector times a DualTensor is not defined: tensors act on the left, \
                 write `t * v` (or `transpose(t) * v` for v^T t)",
            ),
            (op, l, r) => {
                let lt = l.ty().map(|t| t.to_string()).unwrap_or_default();
                let rt = r.ty().map(|t| t.to_string()).unwrap_or_default();
                self.error(
                    b,
                    format!(
                        "type mismatch: `{lt} {op} {rt}` is not defined; `+` and `-` need \
                         two values of the same type (f64 mixes with Hmd), `*` and `/` \
                         also scale a DualVector or DualTensor by an Hmd or f64, and \
                         `DualTensor * DualTensor`, `DualTensor * DualVector` are products"
                    ),
                )
            }
        }
    }

    fn index(&mut self, ix: &syn::ExprIndex) -> Value<T, K> {
        let base = self.expr(&ix.expr);
        let i = match literal_usize(&ix.index) {
            Some(i) if i < 3 => i,
            _ => {
                return self.error(
                    &ix.index,
                    "an index must be an integer literal 0, 1 or 2 (kernels do not compute \
                     indices)",
                )
            }
        };
        match base {
            Value::Vector(v) => Value::Hmd(v.0[i]),
            Value::Tensor(t) => Value::Vector(DualVector(t.0[i])),
            Value::Poison => Value::Poison,
            other => {
                let ty = other.ty().map(|t| t.to_string()).unwrap_or_default();
                self.error(
                    &ix.expr,
                    format!(
                        "cannot index a `{ty}`: `v[i]` is a component of a DualVector, \
                         `t[i]` a row and `t[i][j]` an entry of a DualTensor"
                    ),
                )
            }
        }
    }

    fn call(
        &mut self,
        name: &str,
        name_tokens: TokenStream,
        whole: &Expr,
        args: &[&Expr],
    ) -> Value<T, K> {
        let Some(&(_, sigs, usage)) = FUNCTIONS.iter().find(|f| f.0 == name) else {
            let hint = match name {
                "pow" | "powf" => " (use `powi(x, n)` with an integer literal n)".to_string(),
                "asin" | "acos" => " (use `atan2(y, x)`)".to_string(),
                "log" | "log10" | "log2" => " (use `ln(x)`)".to_string(),
                _ => String::new(),
            };
            return self.error(
                &name_tokens,
                format!(
                    "unknown kernel function `{name}`{hint}; the kernel language has: {}",
                    function_names()
                ),
            );
        };
        let arity = sigs[0].len();
        if args.len() != arity {
            let s = if arity == 1 { "" } else { "s" };
            return self.error(
                &name_tokens,
                format!(
                    "`{name}` takes {arity} argument{s} (`{usage}`, or as a method with the \
                     first argument as receiver), found {}",
                    args.len()
                ),
            );
        }
        // Integer literal positions (`powi`) are read, not evaluated.
        let mut int_arg = None;
        let mut values = Vec::with_capacity(args.len());
        for (k, a) in args.iter().enumerate() {
            if sigs[0][k] == P::I {
                match literal_i32(a) {
                    Some(n) => int_arg = Some(n),
                    None => {
                        self.errors.spanned(
                            a,
                            format!("`{name}` needs an integer literal here, e.g. `{name}(x, 2)`"),
                        );
                        return Value::Poison;
                    }
                }
                values.push(None);
            } else {
                values.push(Some(self.expr(a)));
            }
        }
        if values.iter().flatten().any(|v| matches!(v, Value::Poison)) {
            return Value::Poison;
        }
        let tys: Vec<Option<Ty>> = values
            .iter()
            .map(|v| v.as_ref().and_then(|v| v.ty()))
            .collect();
        let fits = |sig: &[P]| {
            sig.iter()
                .zip(&tys)
                .all(|(p, t)| *p == P::I || t.as_ref().is_some_and(|t| p.accepts(t)))
        };
        let Some(sig) = sigs.iter().find(|s| fits(s)) else {
            let found: Vec<String> = tys
                .iter()
                .map(|t| {
                    t.as_ref()
                        .map(|t| t.to_string())
                        .unwrap_or("integer".into())
                })
                .collect();
            if sigs.len() == 1 {
                // Point at the first argument of the wrong type.
                for (k, (p, t)) in sigs[0].iter().zip(&tys).enumerate() {
                    if *p != P::I && !t.as_ref().is_some_and(|t| p.accepts(t)) {
                        return self.error(
                            args[k],
                            format!(
                                "type mismatch: argument {} of `{name}` must be `{}`, found \
                                 `{}` (`{usage}`)",
                                k + 1,
                                p.name(),
                                found[k]
                            ),
                        );
                    }
                }
            }
            let accepted: Vec<String> = sigs
                .iter()
                .map(|s| {
                    let names: Vec<&str> = s.iter().map(|p| p.name()).collect();
                    format!("({})", names.join(", "))
                })
                .collect();
            return self.error(
                whole,
                format!(
                    "type mismatch: `{name}` takes {}, found ({})",
                    accepted.join(" or "),
                    found.join(", ")
                ),
            );
        };
        let vals: Vec<Value<T, K>> = values
            .into_iter()
            .map(|v| v.unwrap_or(Value::Poison))
            .collect();
        let promote = |k: usize| -> Hmd<T, K> { as_hmd(&vals[k]).expect("checked") };
        apply(name, sig, &vals, int_arg.unwrap_or(0), &promote)
    }
}

/// Applies a checked function to its arguments, using the runtime's generic methods.
fn apply<T: Real, const K: usize>(
    name: &str,
    sig: &[P],
    v: &[Value<T, K>],
    n: i32,
    promote: &dyn Fn(usize) -> Hmd<T, K>,
) -> Value<T, K> {
    use Value as W;
    let real = |k: usize| match v[k] {
        W::Real(x) => x,
        _ => unreachable!("checked: argument {k} is f64"),
    };
    let vector = |k: usize| match &v[k] {
        W::Vector(x) => *x,
        _ => unreachable!("checked: argument {k} is a DualVector"),
    };
    let tensor = |k: usize| match &v[k] {
        W::Tensor(x) => *x,
        _ => unreachable!("checked: argument {k} is a DualTensor"),
    };
    let line = |k: usize| match &v[k] {
        W::Line(x) => *x,
        _ => unreachable!("checked: argument {k} is a Line"),
    };
    let on_real = sig.first() == Some(&P::R);
    match name {
        "sin" | "cos" | "tan" | "sqrt" | "exp" | "ln" | "atan" | "recip" if on_real => {
            let x = real(0);
            W::Real(match name {
                "sin" => x.sin(),
                "cos" => x.cos(),
                "tan" => {
                    let (s, c) = x.sin_cos();
                    s / c
                }
                "sqrt" => x.sqrt(),
                "exp" => x.exp(),
                "ln" => x.ln(),
                "atan" => x.atan2(T::one()),
                _ => T::one() / x,
            })
        }
        "sin" | "cos" | "tan" | "sqrt" | "exp" | "ln" | "atan" | "recip" => {
            let x = promote(0);
            W::Hmd(match name {
                "sin" => x.sin(),
                "cos" => x.cos(),
                "tan" => {
                    let (s, c) = x.sin_cos();
                    s.div_hmd(&c)
                }
                "sqrt" => x.sqrt(),
                "exp" => x.exp(),
                "ln" => x.ln(),
                "atan" => x.atan(),
                _ => x.recip(),
            })
        }
        "sin_cos" if on_real => {
            let (s, c) = real(0).sin_cos();
            W::Tuple(vec![W::Real(s), W::Real(c)])
        }
        "sin_cos" => {
            let (s, c) = promote(0).sin_cos();
            W::Tuple(vec![W::Hmd(s), W::Hmd(c)])
        }
        "atan2" if on_real => W::Real(real(0).atan2(real(1))),
        "atan2" => W::Hmd(promote(0).atan2(&promote(1))),
        "powi" if on_real => W::Real(Hmd::<T, 1>::constant(real(0)).powi(n).re.c[0]),
        "powi" => W::Hmd(promote(0).powi(n)),
        "abs" => W::Real(real(0).abs()),
        "min" => W::Real(real(0).min(real(1))),
        "max" => W::Real(real(0).max(real(1))),
        "real" => W::Real(promote(0).real()),
        "hmd" => W::Hmd(Hmd::from_dual(real(0), real(1))),
        "dot" if sig[0] == P::L => W::Hmd(line(0).dot(&vector(1))),
        "dot" => W::Hmd(vector(0).dot(&vector(1))),
        "cross" if sig[0] == P::L => W::Vector(line(0).cross(&vector(1))),
        "cross" => W::Vector(vector(0).cross(&vector(1))),
        "triple" => W::Hmd(vector(0).triple(&vector(1), &vector(2))),
        "outer" => W::Tensor(vector(0).outer(&vector(1))),
        "skew" => W::Tensor(vector(0).skew()),
        "norm" => {
            let a = vector(0);
            W::Hmd(a.dot(&a).sqrt())
        }
        "transpose" => W::Tensor(tensor(0).transpose()),
        "vector" => W::Vector(DualVector([promote(0), promote(1), promote(2)])),
        "tensor" => W::Tensor(DualTensor([vector(0).0, vector(1).0, vector(2).0])),
        "identity" => W::Tensor(DualTensor::identity()),
        "screw" => W::Tensor(line(0).screw(&promote(1))),
        "image" => W::Vector(line(0).image(&tensor(1))),
        "to_vector" => W::Vector(line(0).to_vector()),
        "scale" => match sig[0] {
            P::H => W::Hmd(promote(0).scale(real(1))),
            P::V => W::Vector(vector(0).scale(&promote(1))),
            _ => W::Tensor(tensor(0).scale(&promote(1))),
        },
        "mul_hmd" => W::Hmd(promote(0).mul_hmd(&promote(1))),
        "div_hmd" => W::Hmd(promote(0).div_hmd(&promote(1))),
        "mul_tensor" => W::Tensor(tensor(0).mul_tensor(&tensor(1))),
        "mul_vector" => W::Vector(tensor(0).mul_vector(&vector(1))),
        _ => unreachable!("every function of FUNCTIONS is applied"),
    }
}

fn as_hmd<T: Real, const K: usize>(v: &Value<T, K>) -> Option<Hmd<T, K>> {
    match v {
        Value::Hmd(h) => Some(*h),
        Value::Real(x) => Some(Hmd::constant(*x)),
        _ => None,
    }
}

fn named_constant(name: &str) -> Option<f64> {
    use core::f64::consts;
    Some(match name {
        "PI" => consts::PI,
        "TAU" => consts::TAU,
        "E" => consts::E,
        "FRAC_PI_2" => consts::FRAC_PI_2,
        "FRAC_PI_4" => consts::FRAC_PI_4,
        "SQRT_2" => consts::SQRT_2,
        "FRAC_1_SQRT_2" => consts::FRAC_1_SQRT_2,
        _ => return None,
    })
}

fn literal_usize(e: &Expr) -> Option<usize> {
    match e {
        Expr::Lit(syn::ExprLit {
            lit: Lit::Int(i), ..
        }) => i.base10_parse().ok(),
        _ => None,
    }
}

fn literal_i32(e: &Expr) -> Option<i32> {
    match e {
        Expr::Lit(syn::ExprLit {
            lit: Lit::Int(i), ..
        }) => i.base10_parse().ok(),
        Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => literal_i32(&u.expr).map(|n| -n),
        Expr::Paren(p) => literal_i32(&p.expr),
        _ => None,
    }
}
