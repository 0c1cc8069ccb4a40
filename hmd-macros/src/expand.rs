//! Expansion of `#[chain3c]` and `#[kernel]` on `proc_macro2` tokens (testable outside
//! the compiler): parse, check, trace with `hmd-codegen`, emit with `quote`.

use crate::errors::Errors;
use crate::interp::{scalar_count, Interp, Value};
use crate::parse::{self, AxesKind, KernelSig, Ty};
use hmd_codegen::abi::{KernelKind, Signature};
use hmd_codegen::{Axes, EmitOptions, KernelSpec, ScalarType, Sym, Tracer, WithOrder};
use proc_macro2::{Literal, Span, TokenStream};
use quote::{format_ident, quote};

pub(crate) fn lit(n: usize) -> Literal {
    Literal::usize_unsuffixed(n)
}

fn f64_lit(x: f64) -> TokenStream {
    let s = format!("{:?}", x.abs());
    let l: Literal = s.parse().expect("a float literal");
    if x.is_sign_negative() {
        quote!((-#l))
    } else {
        quote!(#l)
    }
}

fn f32_lit(x: f64) -> TokenStream {
    let l = Literal::f32_suffixed((x as f32).abs());
    if x.is_sign_negative() {
        quote!((-#l))
    } else {
        quote!(#l)
    }
}

/// `#[chain3c(...)]` on a struct: the struct plus an `impl` with the IK and FK kernels.
pub fn chain3c(attr: TokenStream, item: TokenStream) -> TokenStream {
    let mut errors = Errors::default();
    let item: syn::ItemStruct = match syn::parse2(item.clone()) {
        Ok(s) => s,
        Err(_) => {
            let e = syn::Error::new_spanned(
                &item,
                "`#[chain3c]` goes on a struct that names the robot, e.g. `pub struct PaperArm;`",
            );
            return e.to_compile_error();
        }
    };
    if !item.generics.params.is_empty() {
        errors.spanned(
            &item.generics,
            "the robot struct of `#[chain3c]` cannot be generic: the kernels are `f64` code \
             for one order",
        );
    }
    let attr = parse::chain_attr(attr, &mut errors);
    let lines = match &attr {
        Some(a) if a.axes == AxesKind::Constant => {
            crate::check::chain(&a.joints, &mut errors).map(|c| *c.lines())
        }
        _ => None,
    };
    let (Some(attr), true) = (attr, errors.is_empty()) else {
        let e = errors.to_compile_errors();
        return quote!(#item #e);
    };
    // A missing order or invalid lines were reported above; never expand silently.
    let internal = || {
        let e = syn::Error::new(
            Span::call_site(),
            "internal error of #[chain3c]: no order or no lines, but no error reported",
        )
        .to_compile_error();
        quote!(#item #e)
    };
    let Some(order) = attr.order else {
        return internal();
    };
    let axes = match (attr.axes, lines) {
        (AxesKind::Runtime, _) => Axes::Runtime,
        (AxesKind::Constant, Some(lines)) => Axes::Constant(lines),
        (AxesKind::Constant, None) => return internal(),
    };
    let spec = KernelSpec {
        name: item.ident.to_string(),
        order: order.value,
        axes,
        scalar: attr.scalar,
    };
    let options = EmitOptions {
        tracked: attr.tracked,
        lanes: attr.lanes.on,
        lanes_in_debug: attr.lanes.in_debug,
    };
    let kernels = match hmd_codegen::rust_kernels_no_std_with(&spec, &options) {
        Ok(k) => k,
        Err(e) => {
            let e = syn::Error::new(Span::call_site(), format!("hmd codegen failed: {e}"))
                .to_compile_error();
            return quote!(#item #e);
        }
    };
    let body = chain_impl(&item.ident, &spec, &options, &kernels);
    quote!(#item #body)
}

/// The `impl` block and hidden kernel module of a chain.
fn chain_impl(
    name: &syn::Ident,
    spec: &KernelSpec,
    options: &EmitOptions,
    kernels: &TokenStream,
) -> TokenStream {
    let k = spec.k();
    let f32 = spec.scalar == ScalarType::F32;
    // The scalar of every float buffer and runtime type (`scalar = f32` in the attribute).
    let s = if f32 { quote!(f32) } else { quote!(f64) };
    let num = |x: f64| if f32 { f32_lit(x) } else { f64_lit(x) };
    let (kk, order) = (lit(k), lit(spec.order));
    // Buffer lengths and the flat signatures come from the kernel ABI descriptions.
    let ik_sig = KernelKind::Ik.signature_for(k, &spec.axes, spec.scalar);
    let fk_sig = KernelKind::Fk.signature_for(k, &spec.axes, spec.scalar);
    let err_sig = KernelKind::IkError.signature_for(k, &spec.axes, spec.scalar);
    let len = |sig: &Signature, name: &str| lit(sig.param(name).map_or(0, |p| p.len()));
    let (target_len, joints_len, fk_len) = (
        len(&ik_sig, "target"),
        len(&ik_sig, "joints"),
        len(&fk_sig, "joints"),
    );
    let status_len = len(&ik_sig, "status");
    let (ik_params, ik_args) = (ik_sig.rust_params(), ik_sig.rust_args());
    let (fk_params, fk_args) = (fk_sig.rust_params(), fk_sig.rust_args());
    let (err_params, err_args) = (err_sig.rust_params(), err_sig.rust_args());
    let error_len = len(&err_sig, "error");
    let module = format_ident!("__hmd_chain3c_{}", name);
    let rt = quote!(::hmd_runtime);
    // Batch wrappers, printed from the same ABI descriptions.
    let tracked_sig = KernelKind::IkTracked.signature_for(k, &spec.axes, spec.scalar);
    let mut batched = vec![&ik_sig, &fk_sig, &err_sig];
    if options.tracked {
        batched.push(&tracked_sig);
    }
    let batch = batch_wrappers(&batched, &module);
    let hmd = quote!(#rt::Hmd<#s, #kk>);
    let tensor = quote!(#rt::DualTensor<#s, #kk>);
    let runtime = matches!(spec.axes, Axes::Runtime);
    // The extra leading argument of runtime-axes kernels, typed and flat.
    let (axes_param, axes_arg, axes_flat_arg, lines_expr) = if runtime {
        (
            quote!(lines: &[#rt::Line<#s>; 3],),
            quote!(lines,),
            quote!(&Self::axes_flat(lines),),
            quote!(*lines),
        )
    } else {
        (quote!(), quote!(), quote!(), quote!(Self::lines()))
    };
    let constants = match &spec.axes {
        Axes::Constant(lines) => {
            let line_values = lines.iter().map(|l| {
                let d: Vec<TokenStream> = l.direction().iter().map(|&x| num(x)).collect();
                let m: Vec<TokenStream> = l.moment().iter().map(|&x| num(x)).collect();
                quote!(#rt::Line::new_unchecked([#(#d),*], [#(#m),*]))
            });
            let rows = lines.iter().map(|l| {
                let v: Vec<TokenStream> = l
                    .direction()
                    .iter()
                    .chain(&l.moment())
                    .map(|&x| num(x))
                    .collect();
                quote!([#(#v),*])
            });
            quote! {
                /// The joint lines validated at compile time, base to tip:
                /// `[direction[3], moment[3]]` with unit direction (Eq. 16).
                pub const AXES: [[#s; 6]; 3] = [#(#rows),*];

                /// The joint lines as runtime lines (validated at compile time).
                pub fn lines() -> [#rt::Line<#s>; 3] {
                    [#(#line_values),*]
                }
            }
        }
        // `#[chain3c]` builds 3C specs only (`#[opw]` has its own expansion).
        Axes::Opw(_) | Axes::OpwRuntime => quote!(),
        Axes::Runtime => {
            let mut axes_reads = Vec::new();
            for i in 0..3 {
                let i = lit(i);
                reads(quote!(lines[#i]), &Ty::Line, k, &mut axes_reads);
            }
            quote! {
                /// The flat form `[direction[3], moment[3]]` x 3 of runtime lines (validate
                /// them first, e.g. with `hmd_runtime::Chain3C::new`: the kernels do not
                /// check the Main Theorem's axis conditions).
                pub fn axes_flat(lines: &[#rt::Line<#s>; 3]) -> [#s; 18] {
                    [#(#axes_reads),*]
                }

                /// The Main Theorem's axis conditions on flat axes, branch-free (codegen's
                /// `check_axes_flat`): `flags[0] = 7` (1 unit lines, 2 u2 not parallel to
                /// u1, 4 u2 not parallel to u3) when they hold, as `Chain3C::new` checks.
                #[inline]
                pub fn check_axes_flat(axes: &[#s; 18], flags: &mut [u32; 1]) {
                    #module::check_axes_flat(axes, flags)
                }

                /// Whether `lines` satisfy the axis conditions the kernels assume.
                pub fn axes_valid(lines: &[#rt::Line<#s>; 3]) -> bool {
                    let mut flags = [0u32; 1];
                    Self::check_axes_flat(&Self::axes_flat(lines), &mut flags);
                    flags[0] == 7
                }
            }
        }
    };
    let ik_doc = if runtime {
        "Inverse kinematics for run-time `axes` (3 lines `[direction, moment]`), flat layout \
         (DESIGN.md): target 9 x 2K row major, joints 2 branches x 3 joints x 2K, one status \
         word per branch. Straight-line, branch-free, allocation-free."
    } else {
        "Inverse kinematics, flat layout (DESIGN.md): target 9 x 2K row major, joints 2 \
         branches x 3 joints x 2K (branch 0 the primary solution), one status word per \
         branch. Straight-line, branch-free, allocation-free."
    };
    let fk_doc = if runtime {
        "Forward kinematics for run-time `axes`, flat layout: joints 3 x 2K, target 9 x 2K."
    } else {
        "Forward kinematics, flat layout: joints 3 x 2K, target 9 x 2K row major."
    };
    let mut target_reads = Vec::new();
    reads(quote!(target), &Ty::Tensor, k, &mut target_reads);
    let mut fk_reads = Vec::new();
    for j in 0..3 {
        let j = lit(j);
        reads(quote!(joints[#j]), &Ty::Hmd, k, &mut fk_reads);
    }
    let joints_out = format_ident!("joints");
    let mut offset = 0;
    let ik_joints: Vec<TokenStream> = (0..6)
        .map(|_| build(&joints_out, &Ty::Hmd, k, &mut offset))
        .collect();
    let (ik_b0, ik_b1) = (&ik_joints[0..3], &ik_joints[3..6]);
    let target_out = format_ident!("target");
    let fk_result = build(&target_out, &Ty::Tensor, k, &mut 0);
    let tracked_fns = if options.tracked {
        let (params, args) = (tracked_sig.rust_params(), tracked_sig.rust_args());
        let typed = if f32 {
            quote!()
        } else {
            quote! {
                /// Inverse kinematics on the runtime's types with the running error bound,
                /// like `Chain3C::inverse_tracked`: both branches with the status decided on
                /// the bound, the bound, and the forward-kinematics residual.
                pub fn ik_tracked(#axes_param target: &#tensor) -> #rt::Solution<#kk> {
                    let flat: [f64; #target_len] = [#(#target_reads),*];
                    let mut joints = [0.0 as f64; #joints_len];
                    let mut status = [0u32; #status_len];
                    let mut error = [0.0 as f64; #error_len];
                    Self::ik_tracked_flat(
                        #axes_flat_arg &flat, &mut joints, &mut status, &mut error
                    );
                    let joints: [[#hmd; 3]; 2] = [[#(#ik_b0),*], [#(#ik_b1),*]];
                    let fk0 = Self::fk(#axes_arg &joints[0]);
                    let fk1 = Self::fk(#axes_arg &joints[1]);
                    #rt::Solution {
                        branches: [
                            #rt::Branch {
                                joints: joints[0],
                                status: #rt::Status { 0: status[0] },
                                fk_residual: #rt::residual(&fk0, target),
                                error_estimate: error[0],
                            },
                            #rt::Branch {
                                joints: joints[1],
                                status: #rt::Status { 0: status[1] },
                                fk_residual: #rt::residual(&fk1, target),
                                error_estimate: error[1],
                            },
                        ],
                    }
                }
            }
        };
        quote! {
            /// The inverse with a running error bound (`tracked = true`;
            /// `Chain3C::inverse_tracked_raw`): the joints of `ik_flat`, their status words
            /// decided on the bound (fewer accurate branches rejected than by `ik_flat`'s
            /// conditioning rule), and per branch the bound on the relative error of the
            /// least accurate coefficient (at most 1e-9 on a valid branch). About 4.5 times
            /// the operations of `ik_flat`.
            #[inline]
            pub fn ik_tracked_flat(#params) {
                #module::ik_tracked_flat(#args)
            }

            #typed
        }
    } else {
        quote!()
    };
    let ik_fn = if f32 {
        // `Solution` and `Branch` are f64 types of the runtime: at f32 use `ik_raw` and
        // `ik_error_flat`.
        quote!()
    } else {
        quote! {
            /// Inverse kinematics on the runtime's types, like `Chain3C::inverse`: both
            /// branches with status and forward-kinematics residual (by the generated FK).
            pub fn ik(#axes_param target: &#tensor) -> #rt::Solution<#kk> {
                let (joints, status) = Self::ik_raw(#axes_arg target);
                let flat: [f64; #target_len] = [#(#target_reads),*];
                let mut error = [0.0 as f64; #error_len];
                Self::ik_error_flat(#axes_flat_arg &flat, &mut error);
                let fk0 = Self::fk(#axes_arg &joints[0]);
                let fk1 = Self::fk(#axes_arg &joints[1]);
                #rt::Solution {
                    branches: [
                        #rt::Branch {
                            joints: joints[0],
                            status: status[0],
                            fk_residual: #rt::residual(&fk0, target),
                            error_estimate: error[0],
                        },
                        #rt::Branch {
                            joints: joints[1],
                            status: status[1],
                            fk_residual: #rt::residual(&fk1, target),
                            error_estimate: error[1],
                        },
                    ],
                }
            }

        }
    };
    quote! {
        #[doc(hidden)]
        #[allow(non_snake_case, clippy::all)]
        mod #module {
            #kernels
        }

        impl #name {
            /// The order n: the highest time derivative carried.
            pub const ORDER: usize = #order;
            /// The number of Taylor coefficients K = n + 1.
            pub const K: usize = #kk;
            /// Length of a flat target (9 x 2K).
            pub const TARGET_LEN: usize = #target_len;
            /// Length of the flat IK output (2 branches x 3 joints x 2K).
            pub const JOINTS_LEN: usize = #joints_len;
            /// Length of flat FK input joints (3 x 2K).
            pub const FK_JOINTS_LEN: usize = #fk_len;

            #constants

            #[doc = #ik_doc]
            #[inline]
            pub fn ik_flat(#ik_params) {
                #module::ik_flat(#ik_args)
            }

            #[doc = #fk_doc]
            #[inline]
            pub fn fk_flat(#fk_params) {
                #module::fk_flat(#fk_args)
            }

            #(#batch)*

            /// The IK's error estimate per branch: the estimated relative error of the
            /// branch's least accurate coefficient, the quantity its status bits are decided
            /// on (at most 1e-9 on a valid branch).
            #[inline]
            pub fn ik_error_flat(#err_params) {
                #module::ik_error_flat(#err_args)
            }

            /// Inverse kinematics on the runtime's types: both branches (branch 0 the
            /// primary solution) with their status words.
            pub fn ik_raw(#axes_param target: &#tensor) -> ([[#hmd; 3]; 2], [#rt::Status; 2]) {
                let flat: [#s; #target_len] = [#(#target_reads),*];
                let mut joints = [0.0 as #s; #joints_len];
                let mut status = [0u32; #status_len];
                Self::ik_flat(#axes_flat_arg &flat, &mut joints, &mut status);
                (
                    [[#(#ik_b0),*], [#(#ik_b1),*]],
                    [#rt::Status { 0: status[0] }, #rt::Status { 0: status[1] }],
                )
            }

            #ik_fn

            #tracked_fns

            /// Forward kinematics on the runtime's types: the tip's HMD tensor (Eq. 17).
            pub fn fk(#axes_param joints: &[#hmd; 3]) -> #tensor {
                let flat: [#s; #fk_len] = [#(#fk_reads),*];
                let mut target = [0.0 as #s; #target_len];
                Self::fk_flat(#axes_flat_arg &flat, &mut target);
                #fk_result
            }

            /// The chain as a runtime `Chain3C` (for comparison with the generic kernel).
            pub fn chain(#axes_param) -> #rt::Chain3C<#s> {
                #rt::Chain3C::new_unchecked(#lines_expr)
            }
        }
    }
}

/// The Rust type of a kernel-language type at `K` coefficients.
fn rust_type(ty: &Ty, k: usize) -> TokenStream {
    let kk = lit(k);
    match ty {
        Ty::Real => quote!(f64),
        Ty::Hmd => quote!(::hmd_runtime::Hmd<f64, #kk>),
        Ty::Vector => quote!(::hmd_runtime::DualVector<f64, #kk>),
        Ty::Tensor => quote!(::hmd_runtime::DualTensor<f64, #kk>),
        Ty::Line => quote!(::hmd_runtime::Line<f64>),
        Ty::Tuple(items) => {
            let items = items.iter().map(|t| rust_type(t, k));
            quote!((#(#items,)*))
        }
    }
}

/// Expressions reading the scalars of parameter `x` in the flat layout.
pub(crate) fn reads(x: TokenStream, ty: &Ty, k: usize, out: &mut Vec<TokenStream>) {
    let hmd = |h: TokenStream, out: &mut Vec<TokenStream>| {
        for part in [quote!(re), quote!(du)] {
            for c in 0..k {
                let c = lit(c);
                out.push(quote!(#h.#part.c[#c]));
            }
        }
    };
    match ty {
        Ty::Real => out.push(x),
        Ty::Hmd => hmd(x, out),
        Ty::Vector => {
            for i in 0..3 {
                let i = lit(i);
                hmd(quote!(#x.0[#i]), out);
            }
        }
        Ty::Tensor => {
            for i in 0..3 {
                for j in 0..3 {
                    let (i, j) = (lit(i), lit(j));
                    hmd(quote!(#x.0[#i][#j]), out);
                }
            }
        }
        Ty::Line => {
            for part in [quote!(direction), quote!(moment)] {
                for i in 0..3 {
                    let i = lit(i);
                    out.push(quote!(#x.#part()[#i]));
                }
            }
        }
        Ty::Tuple(_) => unreachable!("parameters are not tuples"),
    }
}

/// The expression building a value of type `ty` from `out[*offset..]`.
pub(crate) fn build(out: &syn::Ident, ty: &Ty, k: usize, offset: &mut usize) -> TokenStream {
    if let Ty::Tuple(items) = ty {
        let parts: Vec<TokenStream> = items.iter().map(|t| build(out, t, k, offset)).collect();
        return quote!((#(#parts,)*));
    }
    let kk = lit(k);
    let mut take = |n: usize| -> Vec<TokenStream> {
        let v = (*offset..*offset + n)
            .map(|i| {
                let i = lit(i);
                quote!(#out[#i])
            })
            .collect();
        *offset += n;
        v
    };
    let hmd = |take: &mut dyn FnMut(usize) -> Vec<TokenStream>| {
        let re = take(k);
        let du = take(k);
        quote!(::hmd_runtime::Hmd::<_, #kk> {
            re: ::hmd_runtime::Multidual { c: [#(#re),*] },
            du: ::hmd_runtime::Multidual { c: [#(#du),*] },
        })
    };
    match ty {
        Ty::Real => {
            let x = take(1);
            quote!(#(#x)*)
        }
        Ty::Hmd => hmd(&mut take),
        Ty::Vector => {
            let c: Vec<TokenStream> = (0..3).map(|_| hmd(&mut take)).collect();
            quote!(::hmd_runtime::DualVector::<_, #kk> { 0: [#(#c),*] })
        }
        Ty::Tensor => {
            let rows: Vec<TokenStream> = (0..3)
                .map(|_| {
                    let c: Vec<TokenStream> = (0..3).map(|_| hmd(&mut take)).collect();
                    quote!([#(#c),*])
                })
                .collect();
            quote!(::hmd_runtime::DualTensor::<_, #kk> { 0: [#(#rows),*] })
        }
        Ty::Line | Ty::Tuple(_) => unreachable!("kernels do not return lines; tuples above"),
    }
}

/// Traces a kernel body at `K` coefficients into a codegen kernel.
struct TraceKernel<'a> {
    sig: &'a KernelSig,
    block: &'a syn::Block,
    errors: &'a mut Errors,
}

impl WithOrder for TraceKernel<'_> {
    type Output = Result<Option<hmd_codegen::Kernel>, hmd_codegen::CodegenError>;

    fn call<const K: usize>(self) -> Self::Output {
        let mut tracer = Tracer::new()?;
        let n_in: usize = self.sig.params.iter().map(|p| scalar_count(&p.ty, K)).sum();
        let inputs = tracer.input_array("__hmd_in", n_in);
        let mut next = inputs.into_iter();
        let mut interp = Interp::<Sym, K>::new(self.errors);
        for p in &self.sig.params {
            let v = Value::from_inputs(&p.ty, &mut || next.next().expect("inputs counted"));
            interp.bind(p.ident.to_string(), v);
        }
        for name in &self.sig.poisoned {
            interp.bind(name.to_string(), Value::Poison);
        }
        let result = interp.block(self.block);
        check_result(&result.ty(), self.sig, self.block, self.errors);
        if !self.errors.is_empty() {
            return Ok(None);
        }
        let mut out = Vec::new();
        result.flatten(&mut out);
        tracer.output("__hmd_out", ScalarType::F64, &out);
        Ok(Some(tracer.finish()))
    }
}

/// Reports a result whose type differs from the signature's, on the final expression.
fn check_result(found: &Option<Ty>, sig: &KernelSig, block: &syn::Block, errors: &mut Errors) {
    let (Some(found), Some(want)) = (found, &sig.result) else {
        return;
    };
    if found == want {
        return;
    }
    let msg = format!(
        "type mismatch: the body's result is `{found}`, but the signature returns `{want}`"
    );
    match block.stmts.last() {
        Some(syn::Stmt::Expr(e, None)) => errors.spanned(e, msg),
        _ => errors.at(sig.result_span, msg),
    }
}

/// `#[kernel(order = N)]` on a function: the function over the runtime's types with a
/// straight-line body traced from the kernel language.
pub fn kernel(attr: TokenStream, item: TokenStream) -> TokenStream {
    let mut errors = Errors::default();
    let func: syn::ItemFn = match syn::parse2(item.clone()) {
        Ok(f) => f,
        Err(_) => {
            return syn::Error::new_spanned(
                &item,
                "`#[kernel]` goes on a free function, e.g. \
                 `fn speed(v: DualVector) -> Hmd { norm(v) }`",
            )
            .to_compile_error()
        }
    };
    let attr = parse::kernel_attr(attr, &mut errors);
    // Without a valid order, check the signature and body at order 0 to report their
    // mistakes too.
    let k = attr.as_ref().map(|a| a.order.value + 1).unwrap_or(1);
    let sig = parse::kernel_sig(&func.sig, k, &mut errors);
    let trace = TraceKernel {
        sig: &sig,
        block: &func.block,
        errors: &mut errors,
    };
    let kernel = match hmd_codegen::with_order(k - 1, trace) {
        Ok(Ok(kernel)) => kernel,
        Ok(Err(e)) | Err(e) => {
            errors.at(Span::call_site(), format!("hmd codegen failed: {e}"));
            None
        }
    };
    let (Some(result_ty), Some(kernel), true) = (
        sig.result.clone(),
        kernel,
        attr.is_some() && errors.is_empty(),
    ) else {
        return fallback(&func, errors);
    };
    let inner = match hmd_codegen::emit_rust_fn(&kernel, "__hmd_kernel") {
        Ok(t) => t,
        Err(e) => {
            errors.at(Span::call_site(), format!("hmd codegen failed: {e}"));
            return fallback(&func, errors);
        }
    };
    let mut inputs = Vec::new();
    let params: Vec<TokenStream> = sig
        .params
        .iter()
        .map(|p| {
            let ident = &p.ident;
            let t = rust_type(&p.ty, k);
            let read = if p.by_ref && p.ty == Ty::Real {
                quote!((*#ident))
            } else {
                quote!(#ident)
            };
            reads(read, &p.ty, k, &mut inputs);
            if p.by_ref {
                quote!(#ident: &#t)
            } else {
                quote!(#ident: #t)
            }
        })
        .collect();
    let n_in = lit(inputs.len());
    let n_out = lit(scalar_count(&result_ty, k));
    let out = format_ident!("__hmd_out");
    let result = build(&out, &result_ty, k, &mut 0);
    let ret = rust_type(&result_ty, k);
    let attrs = &func.attrs;
    let vis = &func.vis;
    let name = &func.sig.ident;
    let fn_token = &func.sig.fn_token;
    quote! {
        #(#attrs)*
        #vis #fn_token #name(#(#params),*) -> #ret {
            #inner
            let __hmd_in: [f64; #n_in] = [#(#inputs),*];
            let mut #out = [0.0f64; #n_out];
            __hmd_kernel(&__hmd_in, &mut #out);
            #result
        }
    }
}

/// On errors: only the errors (the function is not defined).
fn fallback(_func: &syn::ItemFn, errors: Errors) -> TokenStream {
    errors.to_compile_errors()
}

/// The safe `{kind}_many` / `{kind}_many_par` wrappers of a macro's type over the hidden
/// kernel module's batch functions, one pair per signature (shared by `#[chain3c]` and
/// `#[opw]`).
pub(crate) fn batch_wrappers(sigs: &[&Signature], module: &proc_macro2::Ident) -> Vec<TokenStream> {
    let rt = quote!(::hmd_runtime);
    let mut batch = Vec::new();
    for sig in sigs {
        let base = sig.kind().c_suffix();
        let (many, par) = (
            format_ident!("{base}_many"),
            format_ident!("{base}_many_par"),
        );
        let (params, args) = (sig.rust_batch_params(), sig.rust_batch_args());
        let lead = sig.batch_leader().batch_name();
        let doc = format!(
            "Batch of `{base}_flat`: item `i` of every per-item slice as one single call (the \
             same code, so the same results); every slice as long as `{lead}`, else the error \
             names the buffer. Allocates nothing."
        );
        let par_doc = format!(
            "`{base}_many` on `threads` scoped threads (0: the available parallelism), one \
             contiguous chunk each; spawning allocates the threads' stacks (for large batches)."
        );
        batch.push(quote! {
            #[doc = #doc]
            #[inline]
            pub fn #many(#params) -> ::core::result::Result<(), #rt::BatchLengthError> {
                #module::#many(#args)
            }

            #rt::__if_std! {
                #[doc = #par_doc]
                pub fn #par(threads: usize, #params) -> ::core::result::Result<(), #rt::BatchLengthError> {
                    #module::#par(threads, #args)
                }
            }
        });
    }
    batch
}
