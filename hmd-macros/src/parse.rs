//! Parsing of the macro attributes: `#[chain3c(...)]` and `#[kernel(...)]`.
//!
//! Parsing never stops at the first mistake: every key is examined and every error is
//! collected (spanned on the user's token) so that one compilation shows all of them.

use crate::errors::Errors;
use proc_macro2::{Span, TokenStream};
use syn::parse::Parser;
use syn::punctuated::Punctuated;
use syn::spanned::Spanned;
use syn::{Expr, Lit, Meta, Token, UnOp};

/// The largest order the macros accept (`hmd_runtime::MAX_ORDER`).
pub const MAX_ORDER: usize = hmd_runtime::MAX_ORDER;

/// A number given in the attribute, with the tokens it came from.
#[derive(Clone)]
pub struct Given<V> {
    /// The value.
    pub value: V,
    /// The span of the user's tokens.
    pub span: Span,
}

/// Three numbers `[x, y, z]` given in the attribute.
pub type Vec3 = Given<[f64; 3]>;

/// How a joint's line is located: by its moment or by a point on it.
#[derive(Clone)]
pub enum Locator {
    /// `moment = [..]`, the moment `p x direction` about the origin.
    Moment(Vec3),
    /// `point = [..]`, a point of the line.
    Point(Vec3),
}

/// One `joint(direction = [..], moment = [..] | point = [..])`.
#[derive(Clone)]
pub struct JointAttr {
    /// The span of the whole `joint(...)`.
    pub span: Span,
    /// The joint's direction.
    pub direction: Vec3,
    /// Its moment or point.
    pub locator: Locator,
}

/// Where the joint axes of a chain come from.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum AxesKind {
    /// Given in the attribute, validated at compile time and folded into the code.
    Constant,
    /// Passed to the kernel at run time (a calibrated robot).
    Runtime,
}

/// The parsed `#[chain3c(...)]` attribute.
pub struct ChainAttr {
    /// The order n (K = n + 1 coefficients), `None` if missing or wrong.
    pub order: Option<Given<usize>>,
    /// The joints as given, `None` for one with a mistake (already reported).
    pub joints: Vec<Option<JointAttr>>,
    /// Constant or run-time axes.
    pub axes: AxesKind,
    /// The kernels' floating-point type: `scalar = f64` (default) or `scalar = f32`.
    pub scalar: hmd_codegen::ScalarType,
    /// `tracked = true`: also emit `ik_tracked_flat` (the running error bound).
    pub tracked: bool,
    /// `lanes = ...` / `lanes_in_debug = ...`: the batch kernels' SIMD lanes.
    pub lanes: Lanes,
}

/// The batch kernels' SIMD lanes as the `lanes` and `lanes_in_debug` keys ask for them
/// (`#[chain3c]` and `#[opw]`).
#[derive(Clone, Copy)]
pub struct Lanes {
    /// `lanes = false`: the batch kernels loop over the single call.
    pub on: bool,
    /// `lanes_in_debug = true`: the lanes in every build, not only optimized ones.
    pub in_debug: bool,
}

/// Reads the `lanes` and `lanes_in_debug` keys of an attribute.
#[derive(Default)]
pub(crate) struct LanesKeys {
    lanes: Option<bool>,
    in_debug: Option<bool>,
    /// The `lanes_in_debug` item, where an error about it is reported.
    in_debug_item: Option<TokenStream>,
}

impl LanesKeys {
    /// Takes `item` if its key is `lanes` or `lanes_in_debug` (true), else leaves it
    /// (false).
    pub(crate) fn take(&mut self, k: &str, item: &Meta, errors: &mut Errors) -> bool {
        match k {
            "lanes" => {
                bool_key(
                    item,
                    errors,
                    &mut self.lanes,
                    "expected `lanes = false` (the batch kernels loop over the single call: \
                     about half the compile time) or `lanes = true` (the default: SIMD lanes \
                     on x86-64)",
                );
                if self.lanes == Some(true) && !hmd_runtime::HAS_LANES {
                    errors.spanned(
                        item,
                        "`lanes = true` needs Rust 1.89 or later (`hmd_runtime::lanes` is not \
                         built by this compiler); remove the key or write `lanes = false`",
                    );
                }
                true
            }
            "lanes_in_debug" => {
                bool_key(
                    item,
                    errors,
                    &mut self.in_debug,
                    "expected `lanes_in_debug = true` (the SIMD lanes also in builds with \
                     debug assertions, for dev profiles with opt-level >= 1) or \
                     `lanes_in_debug = false` (the default: optimized builds only)",
                );
                if self.in_debug.is_some() && self.in_debug_item.is_none() {
                    self.in_debug_item = Some(quote::ToTokens::to_token_stream(item));
                }
                true
            }
            _ => false,
        }
    }

    /// The lanes asked for; `lanes_in_debug = true` without lanes is an error on it.
    pub(crate) fn finish(self, errors: &mut Errors) -> Lanes {
        let on = self.lanes.unwrap_or(hmd_runtime::HAS_LANES);
        let in_debug = self.in_debug.unwrap_or(false);
        if let (true, false, Some(tokens)) = (in_debug, on, self.in_debug_item) {
            let why = if self.lanes == Some(false) {
                "`lanes = false` turns the lanes off"
            } else {
                "this compiler has no lanes (Rust 1.89 or later: `hmd_runtime::HAS_LANES`)"
            };
            errors.spanned(
                tokens,
                format!("`lanes_in_debug = true` needs the SIMD lanes, but {why}"),
            );
        }
        Lanes {
            on,
            in_debug: in_debug && on,
        }
    }
}

/// The parsed `#[kernel(...)]` attribute.
pub struct KernelAttr {
    /// The order n (K = n + 1 coefficients).
    pub order: Given<usize>,
}

/// Splits attribute tokens into `key = value` / `key(...)` entries.
pub(crate) fn entries(tokens: TokenStream) -> syn::Result<Punctuated<Meta, Token![,]>> {
    Punctuated::<Meta, Token![,]>::parse_terminated.parse2(tokens)
}

/// The key of an entry as a string, or an error for a path like `a::b`.
pub(crate) fn key(meta: &Meta, errors: &mut Errors) -> Option<String> {
    match meta.path().get_ident() {
        Some(ident) => Some(ident.to_string()),
        None => {
            errors.spanned(meta.path(), "expected a key such as `order`, not a path");
            None
        }
    }
}

/// `key = value`, or an error on an entry written as `key` or `key(...)`.
pub(crate) fn value<'a>(meta: &'a Meta, errors: &mut Errors, example: &str) -> Option<&'a Expr> {
    match meta {
        Meta::NameValue(nv) => Some(&nv.value),
        _ => {
            let k = meta
                .path()
                .get_ident()
                .map(|i| i.to_string())
                .unwrap_or_default();
            errors.spanned(meta, format!("expected `{k} = ...`, e.g. `{example}`"));
            None
        }
    }
}

/// The expression inside invisible groups (from `macro_rules!` fragments).
pub(crate) fn ungroup(expr: &Expr) -> &Expr {
    match expr {
        Expr::Group(g) => ungroup(&g.expr),
        e => e,
    }
}

/// The `order = N` key of an attribute, shared by `#[chain3c]` and `#[kernel]`.
#[derive(Default)]
pub(crate) struct OrderKey {
    /// Whether the key was given (even with a bad value).
    pub(crate) seen: bool,
    /// The order, if given and valid.
    pub(crate) value: Option<Given<usize>>,
}

impl OrderKey {
    /// Reads one `order = N` item; a second one is a duplicate-key error.
    pub(crate) fn take(&mut self, item: &Meta, errors: &mut Errors) {
        if self.seen {
            errors.spanned(item.path(), "duplicate key `order`");
            return;
        }
        self.seen = true;
        self.value = value(item, errors, "order = 3").and_then(|e| order(e, errors));
    }
}

/// An order: an integer literal in `0..=MAX_ORDER`.
fn order(expr: &Expr, errors: &mut Errors) -> Option<Given<usize>> {
    let expr = ungroup(expr);
    let msg = format!(
        "the order must be an integer literal from 0 to {MAX_ORDER} \
         (0: pose only, 1: + velocity, 2: + acceleration, 3: + jerk, ...)"
    );
    match expr {
        Expr::Lit(l) => match &l.lit {
            Lit::Int(i) => match i.base10_parse::<usize>() {
                Ok(n) if n <= MAX_ORDER => Some(Given {
                    value: n,
                    span: i.span(),
                }),
                _ => {
                    errors.spanned(
                        i,
                        format!(
                            "order {} is outside the supported range 0..={MAX_ORDER}",
                            i.base10_digits()
                        ),
                    );
                    None
                }
            },
            _ => {
                errors.spanned(expr, msg);
                None
            }
        },
        _ => {
            errors.spanned(expr, msg);
            None
        }
    }
}

/// A number literal, possibly negated: `1`, `0.5`, `-0.7071067811865476`, `1e-3`.
pub(crate) fn number(expr: &Expr) -> Option<f64> {
    match expr {
        Expr::Lit(l) => match &l.lit {
            Lit::Float(f) => f.base10_parse::<f64>().ok(),
            Lit::Int(i) => i.base10_parse::<f64>().ok(),
            _ => None,
        },
        Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => number(&u.expr).map(|x| -x),
        Expr::Paren(p) => number(&p.expr),
        Expr::Group(g) => number(&g.expr),
        _ => None,
    }
}

/// Three number literals `[x, y, z]`.
fn vec3(expr: &Expr, what: &str, errors: &mut Errors) -> Option<Vec3> {
    let expr = ungroup(expr);
    let Expr::Array(array) = expr else {
        errors.spanned(
            expr,
            format!("`{what}` must be an array of three numbers, e.g. `[1.0, 0.0, 0.0]`"),
        );
        return None;
    };
    if array.elems.len() != 3 {
        errors.spanned(
            expr,
            format!(
                "`{what}` needs exactly 3 numbers `[x, y, z]`, found {}",
                array.elems.len()
            ),
        );
        return None;
    }
    let mut out = [0.0; 3];
    let mut ok = true;
    for (o, e) in out.iter_mut().zip(array.elems.iter()) {
        match number(e) {
            Some(x) if x.is_finite() => *o = x,
            Some(_) => {
                errors.spanned(e, "this number is not finite in f64");
                ok = false;
            }
            None => {
                errors.spanned(
                    e,
                    "expected a number literal such as `1.0`, `-0.5` or `2` \
                     (constant names and expressions are not evaluated here)",
                );
                ok = false;
            }
        }
    }
    ok.then_some(Given {
        value: out,
        span: expr.span(),
    })
}

/// Parses `joint(direction = [..], moment = [..])` or `joint(direction = [..], point = [..])`.
fn joint(meta: &Meta, index: usize, errors: &mut Errors) -> Option<JointAttr> {
    let Meta::List(list) = meta else {
        errors.spanned(
            meta,
            "expected `joint(direction = [x, y, z], moment = [x, y, z])` \
             or `joint(direction = [x, y, z], point = [x, y, z])`",
        );
        return None;
    };
    let items = match entries(list.tokens.clone()) {
        Ok(items) => items,
        Err(e) => {
            errors.push(e);
            return None;
        }
    };
    let mut direction: Option<Option<Vec3>> = None;
    let mut locator: Option<(String, Option<Locator>)> = None;
    for item in &items {
        let Some(k) = key(item, errors) else { continue };
        match k.as_str() {
            "direction" => {
                if direction.is_some() {
                    errors.spanned(item.path(), "duplicate key `direction` in this joint");
                    continue;
                }
                let v = value(item, errors, "direction = [1.0, 0.0, 0.0]")
                    .and_then(|e| vec3(e, "direction", errors));
                direction = Some(v);
            }
            "moment" | "point" => {
                if let Some((prev, _)) = &locator {
                    let msg = if *prev == k {
                        format!("duplicate key `{k}` in this joint")
                    } else {
                        format!(
                            "a joint takes either `moment` or `point`, not both \
                             (`{prev}` is already given)"
                        )
                    };
                    errors.spanned(item.path(), msg);
                    continue;
                }
                let v = value(item, errors, &format!("{k} = [0.0, 0.0, 1.0]"))
                    .and_then(|e| vec3(e, &k, errors))
                    .map(|v| {
                        if k == "moment" {
                            Locator::Moment(v)
                        } else {
                            Locator::Point(v)
                        }
                    });
                locator = Some((k, v));
            }
            _ => errors.spanned(
                item.path(),
                format!(
                    "unknown key `{k}` in `joint(...)`; expected `direction` and one of \
                     `moment` or `point`"
                ),
            ),
        }
    }
    if direction.is_none() {
        errors.spanned(
            meta,
            format!("joint {index} needs `direction = [x, y, z]`, the direction of its axis"),
        );
    }
    if locator.is_none() {
        errors.spanned(
            meta,
            format!(
                "joint {index} needs `moment = [x, y, z]` (p x direction) or `point = [x, y, z]` \
                 (a point on its axis)"
            ),
        );
    }
    match (direction, locator) {
        (Some(Some(direction)), Some((_, Some(locator)))) => Some(JointAttr {
            span: meta.span(),
            direction,
            locator,
        }),
        _ => None,
    }
}

/// Parses the tokens of `#[chain3c(...)]`. Errors are collected; what could be read is
/// returned (so that the geometry of well-formed joints is checked too), `None` only
/// when the tokens are not a list of entries.
pub fn chain_attr(tokens: TokenStream, errors: &mut Errors) -> Option<ChainAttr> {
    let items = match entries(tokens) {
        Ok(items) => items,
        Err(e) => {
            errors.push(e);
            return None;
        }
    };
    let mut order_key = OrderKey::default();
    let mut axes: Option<(AxesKind, Span)> = None;
    let mut joints = Vec::new();
    let mut joint_spans = Vec::new();
    let mut axes_invalid = false;
    let mut scalar: Option<hmd_codegen::ScalarType> = None;
    let mut tracked: Option<bool> = None;
    let mut lanes = LanesKeys::default();
    for item in &items {
        let Some(k) = key(item, errors) else { continue };
        if lanes.take(&k, item, errors) {
            continue;
        }
        match k.as_str() {
            "order" => order_key.take(item, errors),
            "tracked" => bool_key(item, errors, &mut tracked, TRACKED_HINT),
            "scalar" => {
                if scalar.is_some() {
                    errors.spanned(item.path(), "duplicate key `scalar`");
                    continue;
                }
                let Some(e) = value(item, errors, "scalar = f32") else {
                    continue;
                };
                match ungroup(e) {
                    Expr::Path(p) if p.path.is_ident("f64") => {
                        scalar = Some(hmd_codegen::ScalarType::F64)
                    }
                    Expr::Path(p) if p.path.is_ident("f32") => {
                        scalar = Some(hmd_codegen::ScalarType::F32)
                    }
                    _ => errors.spanned(
                        e,
                        "expected `scalar = f64` (the default) or `scalar = f32` \
                         (single-precision kernels)",
                    ),
                }
            }
            "axes" => {
                if axes.is_some() {
                    errors.spanned(item.path(), "duplicate key `axes`");
                    continue;
                }
                let Some(e) = value(item, errors, "axes = runtime") else {
                    continue;
                };
                let kind = match ungroup(e) {
                    Expr::Path(p) if p.path.is_ident("runtime") => Some(AxesKind::Runtime),
                    Expr::Path(p) if p.path.is_ident("constant") => Some(AxesKind::Constant),
                    _ => None,
                };
                match kind {
                    Some(kind) => axes = Some((kind, item.span())),
                    None => errors.spanned_then(
                        &mut axes_invalid,
                        e,
                        "expected `axes = runtime` (lines passed at run time) or \
                         `axes = constant` (the default: lines given by `joint(...)`)",
                    ),
                }
            }
            "joint" => {
                joint_spans.push(quote::ToTokens::to_token_stream(item));
                let j = joint(item, joints.len() + 1, errors);
                joints.push(j);
            }
            _ => errors.spanned(
                item.path(),
                format!(
                    "unknown key `{k}`; expected `order`, `joint(...)`, `axes`, `scalar`, \
                     `tracked`, `lanes` or `lanes_in_debug`"
                ),
            ),
        }
    }
    if !order_key.seen {
        errors.at(
            Span::call_site(),
            "missing `order = N`: the highest time derivative carried (0 to 10), \
             e.g. `#[chain3c(order = 3, joint(...), joint(...), joint(...))]`",
        );
    }
    let axes_kind = axes.map(|a| a.0).unwrap_or(AxesKind::Constant);
    match axes_kind {
        // With an invalid `axes` value it is unknown whether joints belong here.
        AxesKind::Constant if axes_invalid => {}
        AxesKind::Constant => {
            let n = joint_spans.len();
            if n < 3 {
                errors.at(
                    Span::call_site(),
                    format!(
                        "a 3C chain has exactly three joints, found {n}: add \
                         `joint(direction = [..], moment = [..])` entries base to tip, \
                         or use `axes = runtime` to pass the lines at run time"
                    ),
                );
            }
            for tokens in joint_spans.iter().skip(3) {
                errors.spanned(
                    tokens,
                    format!("a 3C chain has exactly three joints, found {n}: remove this one"),
                );
            }
        }
        AxesKind::Runtime => {
            for tokens in &joint_spans {
                errors.spanned(
                    tokens,
                    "with `axes = runtime` the joint lines are an argument of the kernel: \
                     remove the `joint(...)` entries, or remove `axes = runtime`",
                );
            }
        }
    }
    Some(ChainAttr {
        order: order_key.value,
        joints,
        axes: axes_kind,
        scalar: scalar.unwrap_or(hmd_codegen::ScalarType::F64),
        tracked: tracked.unwrap_or(false),
        lanes: lanes.finish(errors),
    })
}

/// A `key = true` / `key = false` item into `slot` (`hint` the message for another
/// value; a second occurrence is an error).
/// The hint of a `tracked` key that is not a bool (`#[chain3c]`, `#[opw]`).
pub(crate) const TRACKED_HINT: &str = "expected `tracked = true` (also emit \
    `ik_tracked_flat`, the inverse with a running error bound) or `tracked = false` (the \
    default)";

pub(crate) fn bool_key(item: &Meta, errors: &mut Errors, slot: &mut Option<bool>, hint: &str) {
    let name = item
        .path()
        .get_ident()
        .map(ToString::to_string)
        .unwrap_or_default();
    if slot.is_some() {
        errors.spanned(item.path(), format!("duplicate key `{name}`"));
        return;
    }
    let Some(e) = value(item, errors, &format!("{name} = true")) else {
        return;
    };
    match ungroup(e) {
        Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Bool(b),
            ..
        }) => *slot = Some(b.value),
        _ => errors.spanned(e, hint),
    }
}

/// Parses the tokens of `#[kernel(...)]`. Errors are collected; `None` if any.
pub fn kernel_attr(tokens: TokenStream, errors: &mut Errors) -> Option<KernelAttr> {
    let items = match entries(tokens) {
        Ok(items) => items,
        Err(e) => {
            errors.push(e);
            return None;
        }
    };
    let mut order_key = OrderKey::default();
    for item in &items {
        let Some(k) = key(item, errors) else { continue };
        match k.as_str() {
            "order" => order_key.take(item, errors),
            _ => errors.spanned(
                item.path(),
                format!("unknown key `{k}`; `#[kernel(...)]` takes only `order = N`"),
            ),
        }
    }
    if !order_key.seen {
        errors.at(
            Span::call_site(),
            "missing `order = N`: the highest time derivative carried (0 to 10), \
             e.g. `#[kernel(order = 3)]`",
        );
    }
    Some(KernelAttr {
        order: order_key.value?,
    })
}

/// A type of the kernel language.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Ty {
    /// `f64`: a plain constant (no time derivatives, no dual part).
    Real,
    /// `Hmd`: `hmd_runtime::Hmd<f64, K>`.
    Hmd,
    /// `DualVector`: `hmd_runtime::DualVector<f64, K>`.
    Vector,
    /// `DualTensor`: `hmd_runtime::DualTensor<f64, K>`.
    Tensor,
    /// `Line`: `hmd_runtime::Line<f64>`, a joint axis (parameters only).
    Line,
    /// A tuple of the above (results only).
    Tuple(Vec<Ty>),
}

impl core::fmt::Display for Ty {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Ty::Real => f.write_str("f64"),
            Ty::Hmd => f.write_str("Hmd"),
            Ty::Vector => f.write_str("DualVector"),
            Ty::Tensor => f.write_str("DualTensor"),
            Ty::Line => f.write_str("Line"),
            Ty::Tuple(items) => {
                f.write_str("(")?;
                for (i, t) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{t}")?;
                }
                f.write_str(")")
            }
        }
    }
}

/// A kernel parameter: name, language type, and whether it is passed by reference.
pub struct Param {
    /// The parameter's name.
    pub ident: syn::Ident,
    /// Its language type.
    pub ty: Ty,
    /// `&T` rather than `T`.
    pub by_ref: bool,
}

/// The parsed signature of a `#[kernel]` function.
pub struct KernelSig {
    /// Parameters in order (those with a valid name and type).
    pub params: Vec<Param>,
    /// Names of parameters whose type is wrong (bound to a poisoned value so that the
    /// body is still checked).
    pub poisoned: Vec<syn::Ident>,
    /// The result type, `None` if missing or wrong.
    pub result: Option<Ty>,
    /// The result type's tokens (for error spans).
    pub result_span: Span,
}

const TYPES_HELP: &str = "kernel types are `Hmd`, `DualVector`, `DualTensor`, `Line` \
    (parameters only), `f64`, references to them, and tuples of them as results; \
    the macro fills in `<f64, K>` from `order`";

/// Parses a type written in a kernel signature. `k` is the number of coefficients.
pub fn ty(t: &syn::Type, k: usize, allow_tuple: bool, errors: &mut Errors) -> Option<Ty> {
    match t {
        syn::Type::Paren(p) => ty(&p.elem, k, allow_tuple, errors),
        syn::Type::Group(g) => ty(&g.elem, k, allow_tuple, errors),
        syn::Type::Tuple(tuple) if allow_tuple && !tuple.elems.is_empty() => {
            let items: Vec<Option<Ty>> = tuple
                .elems
                .iter()
                .map(|e| ty(e, k, false, errors))
                .collect();
            items.into_iter().collect::<Option<Vec<_>>>().map(Ty::Tuple)
        }
        syn::Type::Path(p) if p.qself.is_none() => {
            let last = p.path.segments.last()?;
            let name = last.ident.to_string();
            let parsed = match name.as_str() {
                "f64" => Some(Ty::Real),
                "Hmd" => Some(Ty::Hmd),
                "DualVector" => Some(Ty::Vector),
                "DualTensor" => Some(Ty::Tensor),
                "Line" => Some(Ty::Line),
                _ => None,
            };
            let Some(parsed) = parsed else {
                errors.spanned(t, format!("unsupported type in a kernel: {TYPES_HELP}"));
                return None;
            };
            match &last.arguments {
                syn::PathArguments::None => Some(parsed),
                syn::PathArguments::AngleBracketed(args) => {
                    // Accept the spelled-out form when it agrees with `order`.
                    let want = match parsed {
                        Ty::Line => "f64".to_string(),
                        _ => format!("f64, {k}"),
                    };
                    let got = quote::ToTokens::to_token_stream(&args.args)
                        .to_string()
                        .replace(' ', "");
                    if got == want.replace(' ', "") {
                        Some(parsed)
                    } else {
                        errors.spanned(
                            args,
                            format!(
                                "write `{name}` without parameters (the macro makes it \
                                 `{name}<{want}>` from `order`), or exactly `{name}<{want}>`"
                            ),
                        );
                        None
                    }
                }
                syn::PathArguments::Parenthesized(_) => {
                    errors.spanned(t, format!("unsupported type in a kernel: {TYPES_HELP}"));
                    None
                }
            }
        }
        _ => {
            errors.spanned(t, format!("unsupported type in a kernel: {TYPES_HELP}"));
            None
        }
    }
}

/// Parses and checks the signature of a `#[kernel]` function.
pub fn kernel_sig(sig: &syn::Signature, k: usize, errors: &mut Errors) -> KernelSig {
    if let Some(c) = &sig.constness {
        errors.spanned(
            c,
            "a kernel cannot be `const fn` (it calls sqrt, sin, atan2, ...)",
        );
    }
    if let Some(a) = &sig.asyncness {
        errors.spanned(
            a,
            "a kernel cannot be `async`: it is straight-line arithmetic",
        );
    }
    if let Some(u) = &sig.unsafety {
        errors.spanned(u, "a kernel cannot be `unsafe`: the generated code is safe");
    }
    if let Some(abi) = &sig.abi {
        errors.spanned(
            abi,
            "a kernel cannot declare an ABI; for C use the `hmd emit-c` header generator",
        );
    }
    if !sig.generics.params.is_empty() || sig.generics.where_clause.is_some() {
        errors.spanned(
            &sig.generics,
            "a kernel cannot be generic: the scalar is `f64` and the order comes from \
             `#[kernel(order = N)]`",
        );
    }
    if let Some(v) = &sig.variadic {
        errors.spanned(v, "a kernel cannot be variadic");
    }
    let mut params = Vec::new();
    let mut poisoned = Vec::new();
    for input in &sig.inputs {
        match input {
            syn::FnArg::Receiver(r) => {
                errors.spanned(
                    r,
                    "a kernel is a free function: `self` is not supported; \
                     pass the value as a parameter",
                );
            }
            syn::FnArg::Typed(pt) => {
                let ident = match &*pt.pat {
                    syn::Pat::Ident(pi) if pi.by_ref.is_none() && pi.subpat.is_none() => {
                        if let Some(m) = &pi.mutability {
                            errors.spanned(
                                m,
                                "kernel parameters are immutable values: remove `mut` \
                                 and bind new values with `let`",
                            );
                        }
                        Some(pi.ident.clone())
                    }
                    _ => {
                        errors.spanned(
                            &pt.pat,
                            "a kernel parameter must be a plain name such as `x`",
                        );
                        None
                    }
                };
                let (inner, by_ref) = match &*pt.ty {
                    syn::Type::Reference(r) => {
                        if let Some(m) = &r.mutability {
                            errors.spanned(
                                m,
                                "kernel parameters are read-only: use `&T` or `T`, the \
                                 result is returned",
                            );
                        }
                        (&*r.elem, true)
                    }
                    t => (t, false),
                };
                let t = ty(inner, k, false, errors);
                match (ident, t) {
                    (Some(ident), Some(ty)) => params.push(Param { ident, ty, by_ref }),
                    (Some(ident), None) => poisoned.push(ident),
                    _ => {}
                }
            }
        }
    }
    let (result, result_span) = match &sig.output {
        syn::ReturnType::Default => {
            errors.spanned(
                &sig.ident,
                "a kernel returns its result: add a return type such as `-> Hmd` \
                 or `-> (Hmd, DualVector)`",
            );
            (None, sig.ident.span())
        }
        syn::ReturnType::Type(_, t) => {
            let r = match &**t {
                syn::Type::Reference(_) => {
                    errors.spanned(t, "a kernel returns values, not references");
                    None
                }
                _ => ty(t, k, true, errors),
            };
            if r == Some(Ty::Line) {
                errors.spanned(t, "a kernel cannot return a `Line`: return a `DualVector`");
                (None, t.span())
            } else {
                (r, t.span())
            }
        }
    };
    KernelSig {
        params,
        poisoned,
        result,
        result_span,
    }
}
