//! The Rust emitter: proc_macro2 tokens, printable as formatted source.

use crate::abi::{rust_scalar, KernelKind, Signature};
use crate::c::{check_ident, check_params, counts_line};
use crate::c_lanes::LanesPart;
use crate::ir::{fill, rust_f32, Id, Node, Spelling};
use crate::kernels::kernel;
use crate::rust_lanes::{self, block_fn, has_rust_lanes, lanes_fn, RUST_WIDTHS};
use crate::sym::{Kernel, Param, ScalarType, Store};
use crate::{banner, CodegenError, KernelSpec, RobotKind};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

/// Tokens of a filled spelling template (operands are printed tokens).
fn tokens(text: &str) -> TokenStream {
    text.parse()
        .unwrap_or_else(|e| panic!("operation spelling `{text}` is not Rust: {e}"))
}

/// Exact round-trip Rust expression of a constant in `real` (for `F32`: rounded once
/// from the double the graph folded, `f32`-suffixed).
pub(crate) fn literal(x: f64, real: ScalarType) -> TokenStream {
    if real == ScalarType::F32 {
        let f = x as f32;
        return if f.is_nan() {
            quote!(f32::NAN)
        } else if f == f32::INFINITY {
            quote!(f32::INFINITY)
        } else if f == f32::NEG_INFINITY {
            quote!(f32::NEG_INFINITY)
        } else {
            let lit = Literal::f32_suffixed(f.abs());
            if f.is_sign_negative() {
                quote!((-#lit))
            } else {
                quote!(#lit)
            }
        };
    }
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
    match kernel.graph().node(id) {
        Node::Const(b) => literal(f64::from_bits(b), kernel.real()),
        Node::Input(n) => {
            let inp = &kernel.graph().inputs()[n as usize];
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
/// does. `max`, `min` and `select` as in [`emit_rust_fn`].
pub fn emit_rust_body(kernel: &Kernel) -> Result<TokenStream, CodegenError> {
    body(kernel, false, true)
}

/// The elementary functions that `core` lacks (std-only inherent methods), called through
/// `hmd_runtime::Real` when the kernel must build in a `no_std` crate.
const STD_ONLY: &[&str] = &["sqrt", "sin", "cos", "atan2", "exp", "ln"];

/// `f64::sqrt(` -> `<f64 as ::hmd_runtime::Real>::sqrt(` (likewise f32) for [`STD_ONLY`].
fn via_runtime(text: &str) -> String {
    let mut s = text.to_string();
    for t in ["f64", "f32"] {
        for f in STD_ONLY {
            s = s.replace(
                &format!("{t}::{f}("),
                &format!("<{t} as ::hmd_runtime::Real>::{f}("),
            );
        }
    }
    s
}

/// `opaque`: `max`, `min` and `select` read their operands through
/// `core::hint::black_box`, so that LLVM cannot see through them and turn the choice into a
/// conditional jump, which it does for `f64::max`'s NaN test and for selects on combined
/// flags in code like a user's kernel (on x86-64, baseline and AVX2 alike:
/// `codegen/tests/machine_code.rs`, `random_kernels_compile_branch_free_in_rust_and_c`). Each
/// such operand costs a store and a load. The shipped IK, FK and error kernels, whose
/// running error bounds take hundreds of `max` (167 at order 3), are emitted without it:
/// their machine code is checked branch-free by the same tests.
///
/// A comparison or finiteness flag that only status words read is a `bool` temporary
/// (`c12 = a <= b;`, taken `as u32` by the word), not a float: at `opt-level` 3 LLVM
/// vectorized such comparisons and turned the float flag of a lane into a conditional
/// jump (10 in the KR6's order-0 IK), and the conversions cost instructions.
fn body(kernel: &Kernel, runtime_math: bool, opaque: bool) -> Result<TokenStream, CodegenError> {
    check_params(kernel)?;
    let g = kernel.graph();
    let schedule = kernel.schedule();
    let mut stmts = Vec::with_capacity(schedule.len() + 16);
    let mut used = vec![false; kernel.params().len()];
    for &id in &schedule {
        if let Node::Input(n) = g.node(id) {
            let arr = &g.inputs()[n as usize].array;
            if let Some(i) = kernel.params().iter().position(|p| p.name() == arr) {
                used[i] = true;
            }
        }
    }
    for (p, u) in kernel.params().iter().zip(&used) {
        if !u && !matches!(p, Param::Output { .. }) {
            let n = ident(p.name());
            stmts.push(quote!(let _ = #n;));
        }
    }
    let temps = kernel.temp_numbers();
    let f32 = kernel.real() == ScalarType::F32;
    let real = rust_scalar(kernel.real());
    let spell = |t: &str| -> String {
        let t = if f32 { rust_f32(t) } else { t.to_string() };
        if runtime_math {
            via_runtime(&t)
        } else {
            t
        }
    };
    let mut temp_names = Vec::new();
    let mut masks = Vec::new();
    let mut flags = Vec::new();
    let as_double = crate::c::doubles_read(kernel);
    for &id in &schedule {
        let node = g.node(id);
        let Some(info) = node.info() else {
            continue;
        };
        let n = temps[id.index()];
        let t = ident(&format!("t{n}"));
        let ops: Vec<String> = node
            .args()
            .map(|a| operand(kernel, &temps, a).to_string())
            .collect();
        let expr = match info.rust {
            Spelling::Value(f) if opaque && matches!(node, Node::Max(..) | Node::Min(..)) => {
                let f = f.replace("$0", OPAQUE_0).replace("$1", OPAQUE_1);
                tokens(&fill(&spell(&f), &ops))
            }
            Spelling::Value(f) => tokens(&fill(&spell(f), &ops)),
            // A flag that only status words read stays a `bool` (they take it `as u32`):
            // no conversion to a float and back.
            Spelling::Flag(f) if !as_double[id.index()] => {
                let test = tokens(&fill(&spell(f), &ops));
                let c = ident(&format!("c{n}"));
                flags.push(c.clone());
                stmts.push(quote!(#c = #test;));
                continue;
            }
            Spelling::Flag(f) => {
                let test = tokens(&fill(&spell(f), &ops));
                quote!(((#test) as u8) as #real)
            }
            Spelling::Select => {
                let m = ident(&format!("m{n}"));
                masks.push(m.clone());
                let c = tokens(&ops[0]);
                let c = if opaque {
                    quote!(::core::hint::black_box(#c))
                } else {
                    c
                };
                let word = if f32 { quote!(u32) } else { quote!(u64) };
                stmts.push(quote!(#m = ((#c != 0.0) as #word).wrapping_neg();));
                let (a, b) = if opaque {
                    (OPAQUE_1, "::core::hint::black_box($2)")
                } else {
                    ("$1", "$2")
                };
                tokens(&fill(
                    &spell(&format!(
                        "f64::from_bits((f64::to_bits({a}) & {m}) | (f64::to_bits({b}) & !{m}))"
                    )),
                    &ops,
                ))
            }
        };
        temp_names.push(t.clone());
        stmts.push(quote!(#t = #expr;));
    }
    let outputs = kernel.params().iter().filter_map(|p| match p {
        Param::Output { name, ty, .. } => Some((name, ty)),
        _ => None,
    });
    for ((name, ty), stores) in outputs.zip(kernel.stores()) {
        let a = ident(name);
        for (i, s) in stores.iter().enumerate() {
            let i = Literal::usize_unsuffixed(i);
            stmts.push(match (s, ty) {
                (Store::Value(v), ScalarType::F64 | ScalarType::F32) if *ty == kernel.real() => {
                    let x = operand(kernel, &temps, *v);
                    quote!(#a[#i] = #x;)
                }
                (Store::Value(v), ScalarType::F64 | ScalarType::F32) => {
                    let (x, t) = (operand(kernel, &temps, *v), rust_scalar(*ty));
                    quote!(#a[#i] = (#x) as #t;)
                }
                (Store::Value(v), ScalarType::U32) => {
                    let x = operand(kernel, &temps, *v);
                    quote!(#a[#i] = (#x) as u32;)
                }
                // Status words: integer or/shift of the comparison flags.
                (Store::Word(word), _) => {
                    let x = tokens(&word.render(
                        |f| match as_double[f.index()] {
                            true => format!("({} as u32)", operand(kernel, &temps, f)),
                            false => format!("(c{} as u32)", temps[f.index()]),
                        },
                        |n| format!("{n}u32"),
                    ));
                    quote!(#a[#i] = #x;)
                }
            });
        }
    }
    // Temporaries are declared up front, DECL_CHUNK per `let` (deferred initialization,
    // each assigned exactly once): one `let` per temporary would nest one debug-info scope
    // per statement, which overflows LLVM's stack on large kernels in debug builds.
    let mut decls = Vec::new();
    let word = if f32 { quote!(u32) } else { quote!(u64) };
    for (names, ty) in [
        (&temp_names, real.clone()),
        (&masks, word),
        (&flags, quote!(bool)),
    ] {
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

/// Operands read through `core::hint::black_box` (see [`body`]'s `opaque`).
const OPAQUE_0: &str = "::core::hint::black_box($0)";
const OPAQUE_1: &str = "::core::hint::black_box($1)";

/// Temporaries declared per `let` statement.
const DECL_CHUNK: usize = 256;

/// A complete `fn name(params) { .. }` (no visibility; prepend `pub` tokens as needed) with
/// the operation counts as doc lines and lints of straight-line code allowed. `max`, `min`
/// and `select` read their operands through `core::hint::black_box`, so that they compile
/// without a conditional jump (a store and a load per operand).
pub fn emit_rust_fn(kernel: &Kernel, name: &str) -> Result<TokenStream, CodegenError> {
    fn_tokens(
        kernel,
        name,
        TokenStream::new(),
        TokenStream::new(),
        false,
        true,
    )
}

fn fn_tokens(
    kernel: &Kernel,
    name: &str,
    vis: TokenStream,
    doc: TokenStream,
    runtime_math: bool,
    opaque: bool,
) -> Result<TokenStream, CodegenError> {
    check_ident(name, "a function name")?;
    let body = body(kernel, runtime_math, opaque)?;
    let real = rust_scalar(kernel.real());
    let params: Vec<TokenStream> = kernel
        .params()
        .iter()
        .map(|p| match p {
            Param::InputArray { name, len } => {
                let (n, l) = (ident(name), Literal::usize_unsuffixed(*len));
                quote!(#n: &[#real; #l])
            }
            Param::InputScalar { name } => {
                let n = ident(name);
                quote!(#n: #real)
            }
            Param::Output { name, ty, values } => {
                let (n, l, t) = (
                    ident(name),
                    Literal::usize_unsuffixed(values.len()),
                    rust_scalar(*ty),
                );
                quote!(#n: &mut [#t; #l])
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

/// The x86-64 levels of the single call's run-time dispatch (`hmd_runtime::x86_level`):
/// (level, target features), highest first. Below the lowest, the code for the target's
/// baseline. x86-64-v3 (AVX2 + FMA) always; x86-64-v4 (AVX-512: its 32 vector registers)
/// only beside the SIMD lanes, under their cfg (`v4` of [`kernel_tokens`]). Measured on
/// the paper arm's IK (release, Zen 4, `lanes = false` kernels, v3 ÷ v4 time, two runs):
/// 1.00-1.05 at orders 0-3, 1.04-1.12 at orders 4-10; the v4 copy adds 74 % to the
/// release compile time of kernels without lanes (orders 0-10: 88 s to 153 s), 16 % to
/// kernels with lanes, which compile AVX-512 code anyway (orders 3, 7, 9: 74 s to 86 s).
/// So kernels with lanes have both copies, kernels without only v3.
const RUST_LEVELS: [(u8, &str); 2] = [
    (4, "avx2,fma,avx512f,avx512dq,avx512vl,avx512bw"),
    (3, "avx2,fma"),
];

/// `pub fn name(..)`: with `dispatch`, the body in `__{name}_body` (always inlined), one
/// `#[target_feature]` copy per [`RUST_LEVELS`] entry on x86-64, and `name` choosing
/// the copy by `hmd_runtime::x86_level()` (detected once); without, the body in `name`.
/// The copies compute bit for bit what the baseline code computes (Rust contracts no
/// `a * b + c` into an FMA, and the math functions are the same calls).
fn kernel_tokens(
    kernel: &Kernel,
    name: &str,
    doc: &str,
    runtime_math: bool,
    dispatch: bool,
    v4: Option<&TokenStream>,
) -> Result<TokenStream, CodegenError> {
    let doc = format!(" {doc}");
    if !dispatch {
        return fn_tokens(
            kernel,
            name,
            quote!(pub),
            quote!(#[doc = #doc] #[doc = ""]),
            runtime_math,
            false,
        );
    }
    check_ident(name, "a function name")?;
    let body_name = format!("__{name}_body");
    // Public but hidden: the tests compare it with the dispatched copy.
    let mut out = fn_tokens(
        kernel,
        &body_name,
        quote!(pub),
        quote!(#[doc(hidden)] #[inline(always)]),
        runtime_math,
        false,
    )?;
    let real = rust_scalar(kernel.real());
    let params: Vec<TokenStream> = kernel
        .params()
        .iter()
        .map(|p| {
            let n = ident(p.name());
            match p {
                Param::InputArray { len, .. } => {
                    let l = Literal::usize_unsuffixed(*len);
                    quote!(#n: &[#real; #l])
                }
                Param::InputScalar { .. } => quote!(#n: #real),
                Param::Output { ty, values, .. } => {
                    let (l, t) = (Literal::usize_unsuffixed(values.len()), rust_scalar(*ty));
                    quote!(#n: &mut [#t; #l])
                }
            }
        })
        .collect();
    let args: Vec<Ident> = kernel.params().iter().map(|p| ident(p.name())).collect();
    let (body_fn, f) = (ident(&body_name), ident(name));
    let mut branches = Vec::new();
    for (level, features) in RUST_LEVELS {
        // The v4 copy where the lanes are (their cfg), the others on every x86-64 build.
        let cfg = match (level, v4) {
            (4, None) => continue,
            (4, Some(cfg)) => cfg.clone(),
            _ => quote!(target_arch = "x86_64"),
        };
        let copy = ident(&format!("__{name}_v{level}"));
        out.extend(quote! {
            #[cfg(#cfg)]
            #[target_feature(enable = #features)]
            fn #copy(#(#params),*) {
                #body_fn(#(#args),*)
            }
        });
        branches.push(quote! {
            #[cfg(#cfg)]
            if level >= #level {
                unsafe { #copy(#(#args),*) };
                return;
            }
        });
    }
    let dispatch_doc = if v4.is_some() {
        " Dispatched at run time: on x86-64 the copy compiled for AVX-512 (x86-64-v4, in \
         optimized builds, as the SIMD lanes) or for AVX2 + FMA when the CPU has them \
         (`hmd_runtime::x86_level`, detected once; the `unsafe` calls that copy only then), \
         else the baseline code; all compute the same bits."
    } else {
        " Dispatched at run time: on x86-64 the copy compiled for AVX2 + FMA when \
         the CPU has them (`hmd_runtime::x86_level`, detected once; the `unsafe` calls that \
         copy only then), else the baseline code; both compute the same bits."
    };
    out.extend(quote! {
        #[doc = #doc]
        #[doc = ""]
        #[doc = #dispatch_doc]
        #[allow(unsafe_code, clippy::all)]
        pub fn #f(#(#params),*) {
            #[cfg(target_arch = "x86_64")]
            {
                let level = ::hmd_runtime::x86_level();
                #(#branches)*
            }
            #body_fn(#(#args),*)
        }
    });
    Ok(out)
}

/// The Rust doc line of a kernel kind.
fn rust_doc(kind: KernelKind, robot: RobotKind) -> &'static str {
    match (robot, kind) {
        (RobotKind::Opw, KernelKind::Ik) => return "Inverse kinematics of the OPW arm: the 8 branches' joint angles (8 x 6 x K, slot = 4 shoulder + 2 elbow + wrist) and their status words.",
        (RobotKind::Opw, KernelKind::IkError) => return "Error estimate of the OPW inverse: per branch slot (8), the relative error bound its status bits are decided on, from the order-0 conditioning measures; at most 1e-9 on a valid branch, infinite where unreachable, singular or the target is not finite (`hmd_runtime::OpwArm::error_estimates_raw`; a branch that is not FINITE is not valid whatever its estimate).",
        (RobotKind::Opw, KernelKind::IkTracked) => return "Inverse kinematics of the OPW arm with a running error bound: the joints of `ik_flat` (8 x 6 x K), their status words decided on the bound (fewer accurate branches rejected than by `ik_flat`'s conditioning rule), and per branch slot (8) the bound on the relative error of the least accurate joint coefficient (at most 1e-9 on a valid branch, infinite where the slot is not valid by the measures; `hmd_runtime::OpwArm::inverse_tracked_raw`); about 4.5 times the operations of `ik_flat`.",
        (RobotKind::Opw, KernelKind::Fk) => return "Forward kinematics of the OPW arm: the target tensor (9 x 2K, row major) of the joint angles (6 x K).",
        _ => {}
    }
    match kind {
        KernelKind::Ik => "Inverse kinematics: both branches (2 x 3 joints x 2K) and their status words.",
        KernelKind::Fk => "Forward kinematics: the target tensor (9 x 2K, row major) of the joints (3 x 2K).",
        KernelKind::CheckAxes => "Axis conditions of the Main Theorem: `flags[0] = 7` (unit lines 1, u2 not parallel to u1 2, nor to u3 4) when valid.",
        KernelKind::CheckParams => "Conditions of `hmd_runtime::OpwArm::new` on the runtime parameters: `flags[0] = 15` (all finite 1, c2 long enough 2, sqrt(a2^2 + c3^2) long enough 4, sign corrections +1 or -1 8) when valid.",
        KernelKind::IkError => "Error estimate of the inverse kinematics (2 branches): the relative error bound the status bits are decided on; at most 1e-9 on a valid branch (1e-3 for f32 kernels).",
        KernelKind::IkTracked => "Inverse kinematics with a running error bound: the joints of `ik_flat` (2 x 3 joints x 2K), their status words decided on the bound (fewer accurate branches rejected than by `ik_flat`'s conditioning rule), and per branch the bound on the relative error of the least accurate coefficient (at most 1e-9 on a valid branch, 1e-3 for f32 kernels); about 4.5 times the operations of `ik_flat`.",
    }
}

pub(crate) fn kernels(spec: &KernelSpec) -> Result<TokenStream, CodegenError> {
    kernels_with(spec, false, &crate::EmitOptions::default())
}

/// The kernels of `spec`; with `runtime_math` the std-only functions go through
/// `hmd_runtime::Real` (the code then builds in `no_std` crates that depend on the runtime).
pub(crate) fn kernels_with(
    spec: &KernelSpec,
    runtime_math: bool,
    options: &crate::EmitOptions,
) -> Result<TokenStream, CodegenError> {
    spec.validate()?;
    let mut out = TokenStream::new();
    for kind in options.kinds(&spec.axes) {
        let k = kernel(kind, spec)?;
        let sig = kind.signature_for(spec.k(), &spec.axes, spec.scalar);
        let lanes = (sig.has_batch() && options.lanes && has_rust_lanes(&k))
            .then(|| rust_lanes::cfg(options.lanes_in_debug));
        out.extend(kernel_tokens(
            &k,
            kind.rust_name(),
            rust_doc(kind, spec.axes.robot()),
            runtime_math,
            // f64 kernels (f32 ones are for FPU-only embedded targets).
            !matches!(kind, KernelKind::CheckAxes | KernelKind::CheckParams)
                && k.real() == ScalarType::F64,
            lanes.as_ref(),
        )?);
        if sig.has_batch() {
            let single = ident(kind.rust_name());
            let shared = sig.shared_names();
            let hoist = k.hoist(&shared);
            let count = hoist.values.len();
            if let Some(cfg) = &lanes {
                for width in RUST_WIDTHS {
                    let name = kind.rust_name();
                    let shared_part = (count > 0).then_some(LanesPart::Shared(&hoist));
                    for part in std::iter::once(LanesPart::Items(&hoist)).chain(shared_part) {
                        out.extend(lanes_fn(&k, &sig, name, width, cfg, part));
                    }
                    let body = format!("__{name}_lanes{}", width.0);
                    let direct = rust_lanes::direct(&k, &hoist);
                    out.extend(block_fn(
                        &sig,
                        kind.c_suffix(),
                        &body,
                        width,
                        cfg,
                        (count, direct),
                    ));
                }
            }
            out.extend(batch_tokens(
                &sig,
                kind.c_suffix(),
                quote!(#single),
                lanes.as_ref(),
                (count > 0).then_some((kind.rust_name(), count)),
            ));
        }
    }
    Ok(out)
}

/// `pub fn {base}_many(..)` and `pub fn {base}_many_par(threads, ..)` of a kind whose
/// single call is `single`: the lengths checked, then a loop over the items (sequential:
/// nothing allocated) or scoped threads over chunks.
/// `lanes`: the cfg of the lanes blocks to dispatch to, if any.
fn batch_tokens(
    sig: &Signature,
    base: &str,
    single: TokenStream,
    lanes: Option<&TokenStream>,
    hoisted: Option<(&str, usize)>,
) -> TokenStream {
    let (many, par) = (
        ident(&format!("{base}_many")),
        ident(&format!("{base}_many_par")),
    );
    let params = sig.rust_batch_params();
    let checks = sig.rust_batch_checks();
    let body = sig.rust_batch_loop(single);
    let dispatch = lanes.map_or_else(TokenStream::new, |cfg| {
        rust_lanes::dispatch(sig, base, cfg, hoisted)
    });
    let par_body = sig.rust_batch_par(quote!(#many));
    let lead = sig.batch_leader().batch_name();
    let doc = format!(
        " Batch of `{base}`: item `i` of every per-item buffer as one single call (the same \
         code, so the same results); any number of items, each buffer as long as \
         `{lead}` (else the error names the buffer). Allocates nothing."
    );
    let par_doc = format!(
        " `{base}_many` on `threads` scoped threads (0: `std::thread::available_parallelism`), \
         one contiguous chunk each; one thread or item runs on the caller's thread. The \
         kernel allocates nothing; spawning allocates the threads' stacks, so use it for \
         large batches."
    );
    let seq = quote! {
        #[doc = #doc]
        pub fn #many(#params) -> ::core::result::Result<(), ::hmd_runtime::BatchLengthError> {
            #checks
            #dispatch
            #body
            Ok(())
        }
    };
    let par = quote! {
        #[doc = #par_doc]
        pub fn #par(threads: usize, #params) -> ::core::result::Result<(), ::hmd_runtime::BatchLengthError> {
            #checks
            #par_body
        }
    };
    // The thread-parallel variant exists when hmd-runtime is built with `std` (the
    // default), also in a `no_std` crate: it reaches the threads through the runtime.
    quote!(#seq ::hmd_runtime::__if_std! { #par })
}

pub(crate) fn c_bindings(spec: &KernelSpec, prefix: &str) -> Result<String, CodegenError> {
    crate::c::check_ident(prefix, "the prefix")?;
    spec.validate()?;
    let (mut decls, mut wrappers) = (Vec::new(), Vec::new());
    for &kind in KernelKind::for_axes(&spec.axes) {
        let sig: Signature = kind.signature_for(spec.k(), &spec.axes, spec.scalar);
        let (d, w) = sig.rust_ffi(&format!("{prefix}_{}", kind.c_suffix()));
        decls.push(d);
        wrappers.push(w);
        if sig.has_batch() {
            let (d, w) = sig.rust_ffi_batch(&format!("{prefix}_{}_many", kind.c_suffix()));
            decls.push(d);
            wrappers.push(w);
        }
    }
    let tokens = quote! {
        /// The C functions (header compiled with the implementation macro defined).
        pub mod sys {
            extern "C" {
                #(#decls)*
            }
        }
        #(#wrappers)*
    };
    let file: syn::File = syn::parse2(tokens).map_err(|e| CodegenError::Rust(e.to_string()))?;
    let mut s = String::new();
    for l in banner(spec) {
        s.push_str(&format!("// {l}\n"));
    }
    s.push_str(&format!(
        "// Rust bindings of the C header with prefix `{prefix}`.\n\n"
    ));
    s.push_str(&prettyplease::unparse(&file));
    Ok(s)
}

pub(crate) fn source(
    spec: &KernelSpec,
    options: &crate::EmitOptions,
) -> Result<String, CodegenError> {
    let tokens = kernels_with(spec, false, options)?;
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
