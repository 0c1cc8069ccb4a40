//! The lanes form of the Rust batch entry points: the straight-line body of a kernel on
//! `hmd_runtime::lanes` vectors (4 lanes in AVX2 registers, 8 in AVX-512 ones), the items
//! transposed in blocks, chosen at run time by `hmd_runtime::x86_level` (x86-64 only, in
//! optimized builds; the batch is the loop over the single call elsewhere, in debug
//! builds, without `std`, and on CPUs without AVX2 and FMA).
//!
//! Every operation but `sin`, `cos` and `atan2` rounds as the single call's (no FMA
//! contraction in Rust), so an item differs from the single call only through those three
//! functions' last bits (the vector kernels of `hmd_runtime::lanes`, within a few ulps of
//! the C library's).
//!
//! As in the C lanes, runtime axes' or parameters' own operations run once per batch call
//! (`__*_shared<W>`), and the items read them from a `hoisted` array.

use crate::abi::{AbiParam, Role, Signature};
use crate::c_lanes::{LanesPart, HOISTED};
use crate::ir::{Bool, Id, Node};
use crate::moves::{BlockMoves, Group};
use crate::sym::{Hoist, Kernel, Param, ScalarType, Store};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

/// An exact `f64` literal token (finite constants; the others by name).
fn literal_f64(x: f64) -> TokenStream {
    crate::rust::literal(x, ScalarType::F64)
}

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

/// The widths of the Rust lanes: (lanes, `hmd_runtime::lanes` module, target features,
/// the `hmd_runtime::x86_level` they need), widest first.
pub(crate) const RUST_WIDTHS: [(usize, &str, &str, u8); 2] = [
    (8, "x8", "avx2,fma,avx512f,avx512dq,avx512vl,avx512bw", 4),
    (4, "x4", "avx2,fma", 3),
];

/// Whether `kernel` has a Rust lanes form: double precision, array inputs only, outputs
/// of its own type or status words.
pub(crate) fn has_rust_lanes(kernel: &Kernel) -> bool {
    kernel.real() == ScalarType::F64
        && kernel.params().iter().all(|p| match p {
            Param::InputArray { .. } => true,
            Param::InputScalar { .. } => false,
            Param::Output { ty, .. } => *ty == ScalarType::F64 || *ty == ScalarType::U32,
        })
}

/// Where the lanes are compiled and called: x86-64, and by default optimized builds only
/// (without `debug_assertions`: unoptimized, the vector code is slower than the scalar
/// loop, its stack frames (every temporary a vector) overflow a thread's stack at high
/// orders, and a debug build would compile code it never runs); with `in_debug` every
/// build (dev profiles with `opt-level` 1 or more, and tests of the lanes themselves).
pub(crate) fn cfg(in_debug: bool) -> TokenStream {
    if in_debug {
        quote!(target_arch = "x86_64")
    } else {
        quote!(all(target_arch = "x86_64", not(debug_assertions)))
    }
}

/// `fn __{name}_lanes{width}(..)`: the body of `kernel` on vectors of `module`, or the
/// part of it `part` names (`__{name}_shared{width}` for [`LanesPart::Shared`]). The items
/// part, where [`direct`], takes `width` items of every per-item buffer (`&[[f64; N];
/// width]`, status words `&mut [[u32; 2]; width]`) and moves them into lanes and back in
/// the body ([`BlockMoves`]); else it reads and writes block arrays of vectors (`&[V; N]`,
/// status words as integer-valued lanes). Shared inputs (`axes`, `params`) are the single
/// call's arrays, the hoisted values an `[f64; N]`.
pub(crate) fn lanes_fn(
    kernel: &Kernel,
    sig: &Signature,
    name: &str,
    (width, module, features, _): (usize, &str, &str, u8),
    cfg: &TokenStream,
    part: LanesPart,
) -> TokenStream {
    let g = kernel.graph();
    let m = ident(module);
    let vty = quote!(::hmd_runtime::lanes::#m::V);
    let shared = sig.shared_names();
    let (hoist, items) = match part {
        LanesPart::Items(h) => (h, true),
        LanesPart::Shared(h) => (h, false),
    };
    let hoisted = ident(HOISTED);
    let w = Literal::usize_unsuffixed(width);
    let direct = items && direct(kernel, hoist);
    let mut params: Vec<TokenStream> = sig
        .params()
        .iter()
        .filter(|p| items || p.shared_in_batch())
        .map(|p| {
            let (t, l) = (p.rust_scalar(), Literal::usize_unsuffixed(p.len()));
            if p.shared_in_batch() {
                let n = ident(p.batch_name());
                return quote!(#n: &[#t; #l]);
            }
            if !direct {
                let n = ident(p.name());
                return match p.role() {
                    Role::Input => quote!(#n: &[#vty; #l]),
                    Role::Output => quote!(#n: &mut [#vty; #l]),
                };
            }
            let n = ident(p.batch_name());
            match p.role() {
                Role::Input => quote!(#n: &[[#t; #l]; #w]),
                Role::Output => quote!(#n: &mut [[#t; #l]; #w]),
            }
        })
        .collect();
    if !hoist.values.is_empty() {
        let l = Literal::usize_unsuffixed(hoist.values.len());
        params.push(if items {
            quote!(#hoisted: &[f64; #l])
        } else {
            quote!(#hoisted: &mut [f64; #l])
        });
    }
    let temps = kernel.temp_numbers();
    let t_of = |id: Id| ident(&format!("t{}", temps[id.index()]));
    let operand = |id: Id| -> TokenStream {
        match g.node(id) {
            Node::Const(b) => {
                let x = literal_f64(f64::from_bits(b));
                quote!(v::splat(#x))
            }
            Node::Input(n) => {
                let inp = &g.inputs()[n as usize];
                let a = ident(&inp.array);
                let i = Literal::usize_unsuffixed(inp.index.unwrap_or(0));
                if shared.contains(&inp.array.as_str()) {
                    quote!(v::splat(#a[#i]))
                } else if direct {
                    let x = input_name(&inp.array, inp.index.unwrap_or(0));
                    quote!(#x)
                } else {
                    quote!(#a[#i])
                }
            }
            _ => match hoist.slot(id) {
                Some(k) if items => {
                    let k = Literal::usize_unsuffixed(k);
                    quote!(v::splat(#hoisted[#k]))
                }
                _ => {
                    let t = t_of(id);
                    quote!(#t)
                }
            },
        }
    };
    let schedule: Vec<Id> = kernel
        .schedule()
        .into_iter()
        .filter(|id| hoist.once[id.index()] != items)
        .collect();
    // sin and cos of one operand: one `sincos`, at the first of the two.
    let mut cos_of = std::collections::HashMap::new();
    let mut sin_of = std::collections::HashMap::new();
    for &id in &schedule {
        match g.node(id) {
            Node::Sin(a) => {
                sin_of.entry(a).or_insert(id);
            }
            Node::Cos(a) => {
                cos_of.entry(a).or_insert(id);
            }
            _ => {}
        }
    }
    let never_nan = g.never_nan();
    let mut stmts = Vec::with_capacity(schedule.len() + 16);
    let mut names = Vec::new();
    let mut done = std::collections::HashSet::new();
    let mut moves = BlockMoves::new(kernel, sig, hoist, width, true);
    let value = |s: &Store| -> TokenStream {
        match s {
            Store::Value(v) => operand(*v),
            // A status word in the lanes' reals: the constant plus 2^shift times each
            // bit (1 or 0): exact, the bits being distinct.
            Store::Word(word) => {
                let c = literal_f64(f64::from(word.constant));
                let mut x = quote!(v::splat(#c));
                for (shift, bit) in &word.bits {
                    let p = lane_bool(bit, &operand);
                    let scale = literal_f64(f64::from(1u32 << shift));
                    x = quote!(v::add(#x, v::mul(v::splat(#scale), #p)));
                }
                x
            }
        }
    };
    // An output group: its input operands loaded first (an output may be an input).
    let store = |stmts: &mut Vec<TokenStream>, moves: &mut BlockMoves, grp: Group| {
        let p = &sig.params()[grp.param];
        let (elements, due) = moves.output(g, grp, width);
        for due in due {
            stmts.push(load_group(sig, due, width));
        }
        let values: Vec<TokenStream> = elements.iter().map(&value).collect();
        stmts.push(store_group(p, grp, &values, width));
    };
    for &id in &schedule {
        let node = g.node(id);
        if node.info().is_none() {
            continue;
        }
        names.push(t_of(id));
        if !done.contains(&id) {
            if direct {
                for grp in moves.loads(g, node.args().collect::<Vec<_>>()) {
                    stmts.push(load_group(sig, grp, width));
                }
            }
            let o: Vec<TokenStream> = node.args().map(operand).collect();
            let t = t_of(id);
            let pair = match node {
                Node::Sin(a) | Node::Cos(a) => sin_of.get(&a).zip(cos_of.get(&a)),
                _ => None,
            };
            if let Some((&s, &c)) = pair {
                // sin and cos of one operand: one `sincos`, at the first of the two.
                let (ts, tc) = (t_of(s), t_of(c));
                let x = &o[0];
                stmts.push(quote!((#ts, #tc) = v::sincos(#x);));
                done.insert(s);
                done.insert(c);
            } else {
                let expr = match node {
                    Node::Sin(_) | Node::Cos(_) => {
                        let f = if matches!(node, Node::Sin(_)) {
                            quote!(sin)
                        } else {
                            quote!(cos)
                        };
                        let x = &o[0];
                        quote!(v::#f(#x))
                    }
                    Node::Add(..) => call("add", &o),
                    Node::Sub(..) => call("sub", &o),
                    Node::Mul(..) => call("mul", &o),
                    Node::Div(..) => call("div", &o),
                    Node::Neg(..) => call("neg", &o),
                    Node::Sqrt(..) => call("sqrt", &o),
                    Node::Atan2(..) => call("atan2", &o),
                    Node::Exp(..) => call("exp", &o),
                    Node::Ln(..) => call("ln", &o),
                    Node::Abs(..) => call("abs", &o),
                    // With an operand that is never NaN, that one first and no NaN test.
                    Node::Max(..) | Node::Min(..) => {
                        let f = node.head().expect("an operation");
                        match g.ordered_first(&never_nan, id) {
                            Some((a, b)) => call(&format!("{f}_ord"), &[operand(a), operand(b)]),
                            None => call(f, &o),
                        }
                    }
                    Node::Lt(..) => call("lt", &o),
                    Node::Le(..) => call("le", &o),
                    Node::Finite(..) => call("finite", &o),
                    Node::Select(..) => call("select", &o),
                    Node::Const(_) | Node::Input(_) => unreachable!("no info"),
                };
                stmts.push(quote!(#t = #expr;));
            }
        }
        if direct {
            for grp in moves.stores_after(id) {
                store(&mut stmts, &mut moves, grp);
            }
        }
    }
    if !items {
        for (k, &id) in hoist.values.iter().enumerate() {
            let (k, t) = (Literal::usize_unsuffixed(k), t_of(id));
            stmts.push(quote!(#hoisted[#k] = v::store(#t)[0];));
        }
    } else if direct {
        for grp in moves.rest(sig) {
            store(&mut stmts, &mut moves, grp);
        }
    } else {
        // Every output element to its block array.
        let outputs = kernel
            .params()
            .iter()
            .filter(|p| matches!(p, Param::Output { .. }));
        for (p, stores) in outputs.zip(kernel.stores()) {
            let a = ident(p.name());
            for (e, s) in stores.iter().enumerate() {
                let (i, x) = (Literal::usize_unsuffixed(e), value(s));
                stmts.push(quote!(#a[#i] = #x;));
            }
        }
    }
    // Deferred initialization, a chunk of temporaries per `let` (see rust.rs).
    let mut decls = Vec::new();
    for chunk in names.chunks(256) {
        let tys = chunk.iter().map(|_| vty.clone());
        decls.push(if chunk.len() == 1 {
            quote!(let #(#chunk)*: #vty;)
        } else {
            quote!(let (#(#chunk),*): (#(#tys),*);)
        });
    }
    let unused = sig
        .params()
        .iter()
        .filter(|p| items || p.shared_in_batch())
        .map(|p| {
            let n = ident(if direct || p.shared_in_batch() {
                p.batch_name()
            } else {
                p.name()
            });
            quote!(let _ = &#n;)
        });
    // The direct items part is called from the block function twice (whole blocks, the
    // last items): not inlined, one copy of the body.
    let inline = if direct {
        quote!(#[inline(never)])
    } else {
        quote!(#[inline])
    };
    let f = ident(&if items {
        format!("__{name}_lanes{width}")
    } else {
        format!("__{name}_shared{width}")
    });
    quote! {
        #[cfg(#cfg)]
        #[doc(hidden)]
        #[target_feature(enable = #features)]
        #inline
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables, unused_assignments, non_snake_case)]
        pub fn #f(#(#params),*) {
            use ::hmd_runtime::lanes::#m as v;
            #(#unused)*
            #(#decls)*
            #(#stmts)*
        }
    }
}

fn call(f: &str, operands: &[TokenStream]) -> TokenStream {
    let f = ident(f);
    quote!(v::#f(#(#operands),*))
}

/// `fn __{base}_block{width}(..)`: up to `width` items of the batch buffers (at least
/// one) through the lanes body `lanes`, [`direct`] or on block arrays. `hoisted`: the
/// number of the kernel's hoisted values, which the block reads and passes on (none: 0).
pub(crate) fn block_fn(
    sig: &Signature,
    base: &str,
    lanes: &str,
    width: (usize, &str, &str, u8),
    cfg: &TokenStream,
    (hoisted, direct): (usize, bool),
) -> TokenStream {
    if direct {
        block_fn_direct(sig, base, lanes, width, cfg, hoisted)
    } else {
        block_fn_arrays(sig, base, lanes, width, cfg, hoisted)
    }
}

/// The fewest operations in a lanes body's items part for which the Rust lanes move the
/// items in the body ([`BlockMoves`], `direct`) rather than through block arrays. Timed
/// on Zen 5 (paper arm, `scripts/paired_rust_batch`: the two forms in one program, each
/// in both slots, from three copies of each program file), direct / arrays: 0.89 at
/// orders 4 and 8 (3374 and 8216 operations); 0.96 at order 3 (2462), but the bench
/// executable built with the threshold below it put the unchanged order-2 batch 1.2x
/// slower, as rebuilds move identical code; 1.00-1.05 at orders 0-2, where LLVM's loops
/// over the arrays keep the code smaller. The C lanes are direct at every size (0.85-0.88
/// of the arrays' time at orders 0, 3 and 8).
const DIRECT_MIN_OPS: usize = 3000;

/// Whether the Rust lanes of `kernel` (items part: the operations not in `hoist`) move the
/// items in the body ([`DIRECT_MIN_OPS`]).
pub(crate) fn direct(kernel: &Kernel, hoist: &Hoist) -> bool {
    let g = kernel.graph();
    let ops = kernel
        .schedule()
        .into_iter()
        .filter(|id| !hoist.once[id.index()] && g.node(*id).info().is_some())
        .count();
    ops >= DIRECT_MIN_OPS
}

/// The parameters of a block function: the batch call's, and `hoisted` where the kernel
/// hoists values (`hoisted` of them).
fn block_params(sig: &Signature, hoisted: usize) -> TokenStream {
    let params = sig.rust_batch_params();
    if hoisted > 0 {
        let (h, l) = (ident(HOISTED), Literal::usize_unsuffixed(hoisted));
        quote!(#params, #h: &[f64; #l])
    } else {
        params
    }
}

/// Where the whole `width`-element blocks of batch buffer `p` end, moved by
/// `v::load_block` / `v::store_block`: `len` rounded down to the width for f64 buffers,
/// 0 for the others (status words, moved one element at a time).
fn block_end(p: &AbiParam, width: usize) -> usize {
    if p.scalar() == ScalarType::F64 {
        p.len() / width * width
    } else {
        0
    }
}

/// `fn __{base}_block{width}(..)` of a lanes body on block arrays (not [`direct`]): up to
/// `width` items of the batch buffers (at least one), transposed into arrays of vectors
/// (the last item repeated in the unused lanes), the lanes body `lanes` run on them, the
/// items' lanes transposed back. `hoisted`: the number of the
/// kernel's hoisted values, which the block reads and passes on (none: 0).
fn block_fn_arrays(
    sig: &Signature,
    base: &str,
    lanes: &str,
    (width, module, features, _): (usize, &str, &str, u8),
    cfg: &TokenStream,
    hoisted: usize,
) -> TokenStream {
    let m = ident(module);
    let w = Literal::usize_unsuffixed(width);
    let (params, h) = (block_params(sig, hoisted), ident(HOISTED));
    let lead = ident(sig.batch_leader().batch_name());
    let mut body = Vec::new();
    for p in sig.batched() {
        let (b, l) = (ident(p.batch_name()), ident(&format!("{}_l", p.name())));
        let len = Literal::usize_unsuffixed(p.len());
        body.push(quote!(let mut #l = [v::splat(0.0); #len];));
        if p.role() == Role::Input {
            // Whole blocks of `width` elements by shuffles (`v::load_block`), the rest
            // (len % width) one element at a time.
            let end = block_end(p, width);
            let first = Literal::usize_unsuffixed(end);
            if end > 0 {
                body.push(quote! {
                    for e in (0..#first).step_by(#w) {
                        #l[e..e + #w].copy_from_slice(&v::load_block(#b, e));
                    }
                });
            }
            body.push(quote! {
                for (e, x) in #l.iter_mut().enumerate().skip(#first) {
                    let mut a = [0.0; #w];
                    for (lane, al) in a.iter_mut().enumerate() {
                        *al = #b[lane.min(m - 1)][e];
                    }
                    *x = v::load(a);
                }
            });
        }
    }
    let args = sig.params().iter().map(|p| {
        if p.shared_in_batch() {
            let n = ident(p.batch_name());
            quote!(#n)
        } else if p.role() == Role::Input {
            let l = ident(&format!("{}_l", p.name()));
            quote!(&#l)
        } else {
            let l = ident(&format!("{}_l", p.name()));
            quote!(&mut #l)
        }
    });
    let lanes = ident(lanes);
    let args = args.chain((hoisted > 0).then(|| quote!(#h)));
    body.push(quote!(#lanes(#(#args),*);));
    for p in sig.batched().filter(|p| p.role() == Role::Output) {
        let (b, l) = (ident(p.batch_name()), ident(&format!("{}_l", p.name())));
        let conv = if p.scalar() == ScalarType::U32 {
            quote!(as u32)
        } else {
            TokenStream::new()
        };
        let end = block_end(p, width);
        let first = Literal::usize_unsuffixed(end);
        if end > 0 {
            body.push(quote! {
                for e in (0..#first).step_by(#w) {
                    v::store_block(&#l[e..], #b, e);
                }
            });
        }
        body.push(quote! {
            for (e, x) in #l.iter().enumerate().skip(#first) {
                let a = v::store(*x);
                for (item, al) in #b.iter_mut().zip(a) {
                    item[e] = al #conv;
                }
            }
        });
    }
    let f = ident(&format!("__{base}_block{width}"));
    quote! {
        #[cfg(#cfg)]
        #[doc(hidden)]
        #[target_feature(enable = #features)]
        #[allow(clippy::all, clippy::pedantic)]
        pub fn #f(#params) {
            use ::hmd_runtime::lanes::#m as v;
            let m = #lead.len();
            if m == 0 {
                return;
            }
            #(#body)*
        }
    }
}

/// The name of input element `e` of array `array` in a lanes body.
fn input_name(array: &str, e: usize) -> Ident {
    ident(&format!("in_{array}_{e}"))
}

/// The statement loading input group `grp` of a lanes body from its `width` items: a
/// block by `v::load_block` (one load per item and a transposition by shuffles), an
/// element lane by lane.
fn load_group(sig: &Signature, grp: Group, width: usize) -> TokenStream {
    let p = &sig.params()[grp.param];
    let (b, e) = (ident(p.batch_name()), grp.first);
    if grp.block {
        let names = (e..e + width).map(|k| input_name(p.name(), k));
        let at = Literal::usize_unsuffixed(e);
        quote!(let [#(#names),*] = v::load_block(#b, #at);)
    } else {
        let x = input_name(p.name(), e);
        let at = Literal::usize_unsuffixed(e);
        let lanes = (0..width).map(Literal::usize_unsuffixed);
        quote!(let #x = v::load([#(#b[#lanes][#at]),*]);)
    }
}

/// The statement storing output group `grp` of a lanes body, of `values` (one vector per
/// element), to its `width` items: a block by `v::store_block` (a transposition and one
/// store per item), an element lane by lane (status words converted to `u32`).
fn store_group(p: &AbiParam, grp: Group, values: &[TokenStream], width: usize) -> TokenStream {
    let (b, at) = (ident(p.batch_name()), Literal::usize_unsuffixed(grp.first));
    if grp.block {
        return quote!(v::store_block(&[#(#values),*], #b, #at););
    }
    let x = &values[0];
    let conv = if p.scalar() == ScalarType::U32 {
        quote!(as u32)
    } else {
        TokenStream::new()
    };
    let lanes: Vec<Literal> = (0..width).map(Literal::usize_unsuffixed).collect();
    quote! {
        let a = v::store(#x);
        #(#b[#lanes][#at] = a[#lanes] #conv;)*
    }
}

/// `fn __{base}_block{width}(..)`: up to `width` items of the batch buffers (at least
/// one): `width` of them straight to the lanes body `lanes`, fewer (the last items of a
/// batch) copied into `width` items on the stack (the last one repeated), the body run
/// on them and the first results copied back. `hoisted`: the number of the kernel's
/// hoisted values, which the block reads and passes on (none: 0).
fn block_fn_direct(
    sig: &Signature,
    base: &str,
    lanes: &str,
    (width, _, features, _): (usize, &str, &str, u8),
    cfg: &TokenStream,
    hoisted: usize,
) -> TokenStream {
    let w = Literal::usize_unsuffixed(width);
    let (params, h) = (block_params(sig, hoisted), ident(HOISTED));
    let lead = ident(sig.batch_leader().batch_name());
    let lanes = ident(lanes);
    let batched: Vec<&AbiParam> = sig.batched().collect();
    let whole = batched.iter().map(|p| {
        let b = ident(p.batch_name());
        match p.role() {
            Role::Input => quote!(<&[_; #w]>::try_from(#b)),
            Role::Output => quote!(<&mut [_; #w]>::try_from(&mut *#b)),
        }
    });
    let pats = batched.iter().map(|p| {
        let b = ident(p.batch_name());
        quote!(Ok(#b))
    });
    let args = |suffix: &str| {
        let a: Vec<TokenStream> = sig
            .params()
            .iter()
            .map(|p| {
                if p.shared_in_batch() {
                    let n = ident(p.batch_name());
                    quote!(#n)
                } else {
                    let n = ident(&format!("{}{suffix}", p.batch_name()));
                    match p.role() {
                        Role::Input => quote!(&#n),
                        Role::Output => quote!(&mut #n),
                    }
                }
            })
            .chain((hoisted > 0).then(|| quote!(#h)))
            .collect();
        a
    };
    let direct: Vec<TokenStream> = sig
        .params()
        .iter()
        .map(|p| {
            let n = ident(p.batch_name());
            quote!(#n)
        })
        .chain((hoisted > 0).then(|| quote!(#h)))
        .collect();
    let staged = args("_w");
    let mut copy_in = Vec::new();
    let mut copy_out = Vec::new();
    for p in &batched {
        let (b, bw) = (
            ident(p.batch_name()),
            ident(&format!("{}_w", p.batch_name())),
        );
        let (t, l) = (p.rust_scalar(), Literal::usize_unsuffixed(p.len()));
        copy_in.push(match p.role() {
            Role::Input => quote! {
                let mut #bw = [[0 as #t; #l]; #w];
                for (lane, x) in #bw.iter_mut().enumerate() {
                    *x = #b[lane.min(m - 1)];
                }
            },
            Role::Output => quote!(let mut #bw = [[0 as #t; #l]; #w];),
        });
        if p.role() == Role::Output {
            copy_out.push(quote! {
                for (x, y) in #b.iter_mut().zip(&#bw) {
                    *x = *y;
                }
            });
        }
    }
    let f = ident(&format!("__{base}_block{width}"));
    quote! {
        #[cfg(#cfg)]
        #[doc(hidden)]
        #[target_feature(enable = #features)]
        #[allow(clippy::all, clippy::pedantic, unused_mut)]
        pub fn #f(#params) {
            let m = #lead.len();
            if m == 0 {
                return;
            }
            if let (#(#pats),*) = (#(#whole),*) {
                #lanes(#(#direct),*);
                return;
            }
            #(#copy_in)*
            #lanes(#(#staged),*);
            #(#copy_out)*
        }
    }
}

/// The statements at the head of a checked batch call: where `cfg` holds (see [`cfg`]),
/// the widest block function the CPU runs
/// (`hmd_runtime::x86_level`) over chunks of its width, then return; else fall through to
/// the loop over the single call. `hoisted`: the kernel's shared-part function
/// `__{name}_shared{width}` (its `name`) and the number of values it hoists, if any.
pub(crate) fn dispatch(
    sig: &Signature,
    base: &str,
    cfg: &TokenStream,
    hoisted: Option<(&str, usize)>,
) -> TokenStream {
    let mut arms = Vec::new();
    for (width, _, _, level) in RUST_WIDTHS {
        let w = Literal::usize_unsuffixed(width);
        let f = ident(&format!("__{base}_block{width}"));
        let mut chain = None::<TokenStream>;
        let mut pat = None::<TokenStream>;
        for p in sig.batched() {
            let n = ident(p.batch_name());
            let it = match p.role() {
                Role::Input => quote!(#n.chunks(#w)),
                Role::Output => quote!(#n.chunks_mut(#w)),
            };
            chain = Some(match chain {
                None => it,
                Some(c) => quote!(#c.zip(#it)),
            });
            pat = Some(match pat {
                None => quote!(#n),
                Some(pt) => quote!((#pt, #n)),
            });
        }
        let args = sig.rust_batch_args();
        let (prelude, args) = match hoisted {
            Some((name, count)) => {
                let (h, l) = (ident(HOISTED), Literal::usize_unsuffixed(count));
                let shared_fn = ident(&format!("__{name}_shared{width}"));
                let shared = sig
                    .params()
                    .iter()
                    .filter(|p| p.shared_in_batch())
                    .map(|p| ident(p.batch_name()));
                (
                    quote! {
                        let mut #h = [0.0f64; #l];
                        // SAFETY: as below.
                        unsafe { #shared_fn(#(#shared,)* &mut #h) };
                    },
                    quote!(#args, &#h),
                )
            }
            None => (TokenStream::new(), args),
        };
        arms.push(quote! {
            if level >= #level {
                #prelude
                for #pat in #chain {
                    // SAFETY: the CPU has the block's instruction set (x86_level).
                    unsafe { #f(#args) };
                }
                return Ok(());
            }
        });
    }
    quote! {
        #[cfg(#cfg)]
        #[allow(unsafe_code)]
        {
            let level = ::hmd_runtime::x86_level();
            #(#arms)*
        }
    }
}

/// A status bit in the lanes' reals (flags `1.0` / `0.0`): `1 - x`, products, and the or
/// as the larger of the two (flags are never NaN, so `max_ord`).
fn lane_bool(bit: &Bool, operand: &impl Fn(Id) -> TokenStream) -> TokenStream {
    match bit {
        Bool::Flag(f) => operand(*f),
        Bool::Not(x) => {
            let x = lane_bool(x, operand);
            quote!(v::sub(v::splat(1.0), #x))
        }
        Bool::And(xs) => {
            let mut p = lane_bool(&xs[0], operand);
            for x in &xs[1..] {
                let x = lane_bool(x, operand);
                p = quote!(v::mul(#p, #x));
            }
            p
        }
        Bool::Or(a, b) => {
            let (a, b) = (lane_bool(a, operand), lane_bool(b, operand));
            quote!(v::max_ord(#a, #b))
        }
    }
}
