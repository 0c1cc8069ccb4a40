//! The Rust emitter: proc_macro2 tokens, printable as formatted source.

use crate::c::{check_ident, check_params, counts_line};
use crate::ir::{Id, Node};
use crate::sym::{Kernel, Param, ScalarType};
use crate::{banner, check_axes_kernel, fk_kernel, ik_kernel, Axes, CodegenError, KernelSpec};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

/// Exact round-trip Rust expression of a constant.
fn literal(x: f64) -> TokenStream {
    if x.is_nan() {
        quote!(f64::NAN)
    } else if x == f64::INFINITY {
        quote!(f64::INFINITY)
    } else if x == f64::NEG_INFINITY {
        quote!(f64::NEG_INFINITY)
    } else {
        let s = format!("{:?}", x.abs());
        let lit: Literal = s.parse().expect("a float literal");
        if x.is_sign_negative() {
            quote!((-#lit))
        } else {
            quote!(#lit)
        }
    }
}

fn operand(kernel: &Kernel, temps: &[u32], id: Id) -> TokenStream {
    match kernel.graph.node(id) {
        Node::Const(b) => literal(f64::from_bits(b)),
        Node::Input(n) => {
            let inp = &kernel.graph.inputs()[n as usize];
            let a = ident(&inp.array);
            match inp.index {
                Some(i) => {
                    let i = Literal::usize_unsuffixed(i);
                    quote!(#a[#i])
                }
                None => quote!(#a),
            }
        }
        _ => {
            let t = ident(&format!("t{}", temps[id.index()]));
            quote!(#t)
        }
    }
}

/// The statements of a traced kernel: reads its inputs and writes its outputs by their
/// parameter names (input arrays `&[f64; N]` or scalars `f64`, outputs `&mut [T; N]`), for
/// a caller-written signature. Straight-line: temporaries declared up front (deferred
/// initialization, each assigned once), then assignments and stores. The caller's function
/// should allow `unused_parens`, `clippy::all` and `clippy::pedantic`, as [`emit_rust_fn`]
/// does.
pub fn emit_rust_body(kernel: &Kernel) -> Result<TokenStream, CodegenError> {
    check_params(kernel)?;
    let g = &kernel.graph;
    let schedule = kernel.schedule();
    let mut stmts = Vec::with_capacity(schedule.len() + 16);
    let mut used = vec![false; kernel.params.len()];
    for &id in &schedule {
        if let Node::Input(n) = g.node(id) {
            let arr = &g.inputs()[n as usize].array;
            if let Some(i) = kernel.params.iter().position(|p| p.name() == arr) {
                used[i] = true;
            }
        }
    }
    for (p, u) in kernel.params.iter().zip(&used) {
        if !u && !matches!(p, Param::Output { .. }) {
            let n = ident(p.name());
            stmts.push(quote!(let _ = #n;));
        }
    }
    let mut temps = vec![u32::MAX; g.len()];
    let mut next = 0u32;
    let mut temp_names = Vec::new();
    let mut masks = Vec::new();
    for &id in &schedule {
        let node = g.node(id);
        if matches!(node, Node::Const(_) | Node::Input(_)) {
            continue;
        }
        let n = next;
        next += 1;
        temps[id.index()] = n;
        let t = ident(&format!("t{n}"));
        let o = |a: Id| operand(kernel, &temps, a);
        let expr = match node {
            Node::Add(a, b) => {
                let (a, b) = (o(a), o(b));
                quote!(#a + #b)
            }
            Node::Sub(a, b) => {
                let (a, b) = (o(a), o(b));
                quote!(#a - #b)
            }
            Node::Mul(a, b) => {
                let (a, b) = (o(a), o(b));
                quote!(#a * #b)
            }
            Node::Div(a, b) => {
                let (a, b) = (o(a), o(b));
                quote!(#a / #b)
            }
            Node::Neg(a) => {
                let a = o(a);
                quote!(-#a)
            }
            Node::Sqrt(a) => {
                let a = o(a);
                quote!(f64::sqrt(#a))
            }
            Node::Sin(a) => {
                let a = o(a);
                quote!(f64::sin(#a))
            }
            Node::Cos(a) => {
                let a = o(a);
                quote!(f64::cos(#a))
            }
            Node::Atan2(a, b) => {
                let (a, b) = (o(a), o(b));
                quote!(f64::atan2(#a, #b))
            }
            Node::Exp(a) => {
                let a = o(a);
                quote!(f64::exp(#a))
            }
            Node::Ln(a) => {
                let a = o(a);
                quote!(f64::ln(#a))
            }
            Node::Abs(a) => {
                let a = o(a);
                quote!(f64::abs(#a))
            }
            Node::Max(a, b) => {
                let (a, b) = (o(a), o(b));
                quote!(f64::max(#a, #b))
            }
            Node::Min(a, b) => {
                let (a, b) = (o(a), o(b));
                quote!(f64::min(#a, #b))
            }
            Node::Lt(a, b) => {
                let (a, b) = (o(a), o(b));
                quote!(((#a < #b) as u8) as f64)
            }
            Node::Le(a, b) => {
                let (a, b) = (o(a), o(b));
                quote!(((#a <= #b) as u8) as f64)
            }
            Node::Finite(a) => {
                let a = o(a);
                quote!(((f64::abs(#a) <= f64::MAX) as u8) as f64)
            }
            Node::Select(c, a, b) => {
                let (c, a, b) = (o(c), o(a), o(b));
                let m = ident(&format!("m{n}"));
                masks.push(m.clone());
                stmts.push(quote!(#m = ((#c != 0.0) as u64).wrapping_neg();));
                quote!(f64::from_bits((f64::to_bits(#a) & #m) | (f64::to_bits(#b) & !#m)))
            }
            Node::Const(_) | Node::Input(_) => unreachable!(),
        };
        temp_names.push(t.clone());
        stmts.push(quote!(#t = #expr;));
    }
    for p in &kernel.params {
        if let Param::Output { name, ty, values } = p {
            let a = ident(name);
            for (i, &v) in values.iter().enumerate() {
                let x = operand(kernel, &temps, v);
                let i = Literal::usize_unsuffixed(i);
                stmts.push(match ty {
                    ScalarType::F64 => quote!(#a[#i] = #x;),
                    ScalarType::U32 => quote!(#a[#i] = (#x) as u32;),
                });
            }
        }
    }
    // Temporaries are declared up front, DECL_CHUNK per `let` (deferred initialization,
    // each assigned exactly once): one `let` per temporary would nest one debug-info scope
    // per statement, which overflows LLVM's stack on large kernels in debug builds.
    let mut decls = Vec::new();
    for (names, ty) in [(&temp_names, quote!(f64)), (&masks, quote!(u64))] {
        for chunk in names.chunks(DECL_CHUNK) {
            let tys = chunk.iter().map(|_| ty.clone());
            decls.push(if chunk.len() == 1 {
                quote!(let #(#chunk)*: #ty;)
            } else {
                quote!(let (#(#chunk),*): (#(#tys),*);)
            });
        }
    }
    Ok(quote!(#(#decls)* #(#stmts)*))
}

/// Temporaries declared per `let` statement.
const DECL_CHUNK: usize = 256;

/// A complete `fn name(params) { .. }` (no visibility; prepend `pub` tokens as needed) with
/// the operation counts as doc lines and lints of straight-line code allowed.
pub fn emit_rust_fn(kernel: &Kernel, name: &str) -> Result<TokenStream, CodegenError> {
    fn_tokens(kernel, name, TokenStream::new(), TokenStream::new())
}

fn fn_tokens(
    kernel: &Kernel,
    name: &str,
    vis: TokenStream,
    doc: TokenStream,
) -> Result<TokenStream, CodegenError> {
    check_ident(name, "a function name")?;
    let body = emit_rust_body(kernel)?;
    let params: Vec<TokenStream> = kernel
        .params
        .iter()
        .map(|p| match p {
            Param::InputArray { name, len } => {
                let (n, l) = (ident(name), Literal::usize_unsuffixed(*len));
                quote!(#n: &[f64; #l])
            }
            Param::InputScalar { name } => {
                let n = ident(name);
                quote!(#n: f64)
            }
            Param::Output { name, ty, values } => {
                let (n, l) = (ident(name), Literal::usize_unsuffixed(values.len()));
                match ty {
                    ScalarType::F64 => quote!(#n: &mut [f64; #l]),
                    ScalarType::U32 => quote!(#n: &mut [u32; #l]),
                }
            }
        })
        .collect();
    let [a, b] = counts_line(&kernel.counts_before(), &kernel.counts_after());
    let (a, b) = (format!(" {a}"), format!(" {b}"));
    let f = ident(name);
    Ok(quote! {
        #doc
        #[doc = #a]
        #[doc = #b]
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables, non_snake_case)]
        #vis fn #f(#(#params),*) {
            #body
        }
    })
}

fn kernel_tokens(kernel: &Kernel, name: &str, doc: &str) -> Result<TokenStream, CodegenError> {
    let doc = format!(" {doc}");
    fn_tokens(kernel, name, quote!(pub), quote!(#[doc = #doc] #[doc = ""]))
}

pub(crate) fn kernels(spec: &KernelSpec) -> Result<TokenStream, CodegenError> {
    spec.validate()?;
    let ik = ik_kernel(spec)?;
    let fk = fk_kernel(spec)?;
    let ik = kernel_tokens(
        &ik,
        "ik_flat",
        "Inverse kinematics: both branches (2 x 3 joints x 2K) and their status words.",
    )?;
    let fk = kernel_tokens(
        &fk,
        "fk_flat",
        "Forward kinematics: the target tensor (9 x 2K, row major) of the joints (3 x 2K).",
    )?;
    if spec.axes == Axes::Runtime {
        let check = kernel_tokens(
            &check_axes_kernel()?,
            "check_axes_flat",
            "Axis conditions of the Main Theorem: `flags[0] = 7` (unit lines 1, u2 not parallel to u1 2, nor to u3 4) when valid.",
        )?;
        return Ok(quote!(#ik #fk #check));
    }
    Ok(quote!(#ik #fk))
}

pub(crate) fn source(spec: &KernelSpec) -> Result<String, CodegenError> {
    let tokens = kernels(spec)?;
    let file: syn::File = syn::parse2(tokens).map_err(|e| CodegenError::Rust(e.to_string()))?;
    let mut s = String::new();
    for l in banner(spec) {
        s.push_str(&format!("// {l}\n"));
    }
    s.push_str(&format!(
        "// K = {} coefficients; layouts as in the codegen crate docs.\n\n",
        spec.k()
    ));
    s.push_str(&prettyplease::unparse(&file));
    Ok(s)
}
