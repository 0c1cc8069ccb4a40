//! `#[opw(...)]`: the IK and FK kernels of an OPW arm (6R, ortho-parallel basis, spherical
//! wrist): parse and check the attribute (every mistake spanned, several collected),
//! trace `hmd_runtime::OpwArm` with `hmd-codegen`, emit the `impl` with `quote`.

use crate::errors::Errors;
use crate::expand::{build, lit, reads};
use crate::parse::{
    bool_key, entries, key, number, ungroup, value, Given, Lanes, LanesKeys, OrderKey, Ty,
    TRACKED_HINT,
};
use hmd_codegen::abi::{KernelKind, Signature};
use hmd_codegen::{Axes, KernelSpec, ScalarType};
use hmd_runtime::{OpwArm, OpwError, OpwParameter, OpwParameters};
use proc_macro2::{Span, TokenStream};
use quote::{format_ident, quote};
use syn::spanned::Spanned;
use syn::{Expr, Meta};

/// The seven lengths, in the attribute's order, with what each is.
const LENGTHS: [(&str, &str); 7] = [
    ("a1", "the offset of joint 2 from joint 1 along x"),
    ("a2", "the offset of the wrist centre from joint 3 along x"),
    ("b", "the lateral offset along y"),
    ("c1", "the height of joint 2 above the base"),
    ("c2", "the length from joint 2 to joint 3"),
    ("c3", "the length from joint 3 to the wrist centre"),
    ("c4", "the length from the wrist centre to the flange"),
];

/// The parsed `#[opw(...)]` attribute.
struct OpwAttr {
    order: Option<Given<usize>>,
    /// `lanes = ...` / `lanes_in_debug = ...`.
    lanes: Lanes,
    /// `tracked = true`: also emit `ik_tracked_flat` (the running error bound).
    tracked: bool,
    runtime: bool,
    /// Each length with the tokens it came from (errors span all of `-0.3`).
    lengths: [Option<(f64, TokenStream)>; 7],
    offsets: Option<Given<[f64; 6]>>,
    signs: Option<Given<[i8; 6]>>,
}

/// Reads a key once: a second one is a duplicate-key error.
fn once(seen: &mut bool, item: &Meta, k: &str, errors: &mut Errors) -> bool {
    if *seen {
        errors.spanned(item.path(), format!("duplicate key `{k}`"));
        return false;
    }
    *seen = true;
    true
}

/// A finite number literal.
fn finite(e: &Expr, what: &str, errors: &mut Errors) -> Option<f64> {
    match number(ungroup(e)) {
        Some(x) if x.is_finite() => Some(x),
        Some(_) => {
            errors.spanned(e, format!("{what}: this number is not finite in f64"));
            None
        }
        None => {
            errors.spanned(
                e,
                format!(
                    "{what} must be a number literal such as `0.315`, `-0.035` or `0` \
                     (constant names and expressions are not evaluated here)"
                ),
            );
            None
        }
    }
}

/// Six numbers `[..]` (one per joint), each read by `each`.
fn six<T: Copy + Default>(
    e: &Expr,
    what: &str,
    example: &str,
    errors: &mut Errors,
    mut each: impl FnMut(&Expr, usize, &mut Errors) -> Option<T>,
) -> Option<Given<[T; 6]>> {
    let e = ungroup(e);
    let Expr::Array(array) = e else {
        errors.spanned(
            e,
            format!("`{what}` must be an array of 6 numbers, joints 1 to 6, e.g. `{example}`"),
        );
        return None;
    };
    if array.elems.len() != 6 {
        errors.spanned(
            e,
            format!(
                "`{what}` needs 6 values (joints 1 to 6), found {}",
                array.elems.len()
            ),
        );
        return None;
    }
    let mut out = [T::default(); 6];
    let mut ok = true;
    for (j, (o, x)) in out.iter_mut().zip(array.elems.iter()).enumerate() {
        match each(x, j + 1, errors) {
            Some(v) => *o = v,
            None => ok = false,
        }
    }
    ok.then_some(Given {
        value: out,
        span: e.span(),
    })
}

fn parse_attr(tokens: TokenStream, errors: &mut Errors) -> Option<OpwAttr> {
    let items = match entries(tokens) {
        Ok(items) => items,
        Err(e) => {
            errors.push(e);
            return None;
        }
    };
    let mut order_key = OrderKey::default();
    let mut lengths: [Option<(f64, TokenStream)>; 7] = Default::default();
    let mut length_seen = [false; 7];
    let mut length_items: Vec<TokenStream> = Vec::new();
    let (mut offsets_seen, mut signs_seen, mut params_seen, mut scalar_seen) =
        (false, false, false, false);
    let mut offsets = None;
    let mut signs = None;
    let mut runtime = false;
    let mut params_invalid = false;
    let mut lanes = LanesKeys::default();
    let mut tracked: Option<bool> = None;
    for item in &items {
        let Some(k) = key(item, errors) else { continue };
        if lanes.take(&k, item, errors) {
            continue;
        }
        if let Some(i) = LENGTHS.iter().position(|(n, _)| *n == k) {
            if !once(&mut length_seen[i], item, &k, errors) {
                continue;
            }
            length_items.push(quote::ToTokens::to_token_stream(item));
            let example = format!("{k} = 0.315");
            if let Some(e) = value(item, errors, &example) {
                lengths[i] = finite(e, &format!("`{k}`"), errors)
                    .map(|x| (x, quote::ToTokens::to_token_stream(e)));
            }
            continue;
        }
        match k.as_str() {
            "order" => order_key.take(item, errors),
            "offsets" => {
                if !once(&mut offsets_seen, item, &k, errors) {
                    continue;
                }
                let example = "offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0]";
                if let Some(e) = value(item, errors, example) {
                    offsets = six(e, "offsets", example, errors, |x, j, errors| {
                        finite(x, &format!("the offset of joint {j}"), errors)
                    });
                }
            }
            "sign_corrections" => {
                if !once(&mut signs_seen, item, &k, errors) {
                    continue;
                }
                let example = "sign_corrections = [1, 1, 1, 1, 1, 1]";
                if let Some(e) = value(item, errors, example) {
                    signs = six(e, "sign_corrections", example, errors, |x, j, errors| {
                        let v = number(ungroup(x));
                        match v {
                            _ if v == Some(1.0) => Some(1i8),
                            _ if v == Some(-1.0) => Some(-1i8),
                            _ => {
                                let found = quote::ToTokens::to_token_stream(x).to_string();
                                errors.spanned(
                                    x,
                                    format!(
                                        "the sign correction of joint {j} must be `1` or `-1`, \
                                         found `{found}`"
                                    ),
                                );
                                None
                            }
                        }
                    });
                }
            }
            "params" => {
                if !once(&mut params_seen, item, &k, errors) {
                    continue;
                }
                let Some(e) = value(item, errors, "params = runtime") else {
                    continue;
                };
                match ungroup(e) {
                    Expr::Path(p) if p.path.is_ident("runtime") => runtime = true,
                    Expr::Path(p) if p.path.is_ident("constant") => runtime = false,
                    _ => errors.spanned_then(
                        &mut params_invalid,
                        e,
                        "expected `params = runtime` (the arm's parameters passed at run time, \
                         for a calibrated arm) or `params = constant` (the default: the \
                         parameters given here)",
                    ),
                }
            }
            "tracked" => bool_key(
                item,
                errors,
                &mut tracked,
                TRACKED_HINT,
            ),
            "scalar" => {
                if !once(&mut scalar_seen, item, &k, errors) {
                    continue;
                }
                let Some(e) = value(item, errors, "scalar = f64") else {
                    continue;
                };
                match ungroup(e) {
                    Expr::Path(p) if p.path.is_ident("f64") => {}
                    _ => errors.spanned(
                        e,
                        "OPW kernels are double precision only: `scalar = f64` (the default); \
                         the status tolerances of `hmd_runtime::OpwArm` are those of f64",
                    ),
                }
            }
            _ => errors.spanned(
                item.path(),
                format!(
                    "unknown key `{k}`; expected `order`, the lengths `a1`, `a2`, `b`, `c1`, \
                     `c2`, `c3`, `c4`, `offsets`, `sign_corrections`, `params`, `scalar`, `tracked`, \
                     `lanes` or `lanes_in_debug`"
                ),
            ),
        }
    }
    if !order_key.seen {
        errors.at(
            Span::call_site(),
            "missing `order = N`: the highest time derivative carried (0 to 10), \
             e.g. `#[opw(order = 3, a1 = .., a2 = .., b = .., c1 = .., c2 = .., c3 = .., c4 = ..)]`",
        );
    }
    if runtime {
        for tokens in &length_items {
            errors.spanned(
                tokens,
                "with `params = runtime` the arm's parameters are an argument of the kernels: \
                 remove the lengths, or remove `params = runtime`",
            );
        }
        for (seen, k) in [(offsets_seen, "offsets"), (signs_seen, "sign_corrections")] {
            if seen {
                let item = items
                    .iter()
                    .find(|i| i.path().is_ident(k))
                    .expect("a seen key");
                errors.spanned(
                    item,
                    format!(
                        "with `params = runtime` the {k} are part of the runtime parameters: \
                         remove `{k}`"
                    ),
                );
            }
        }
    } else if !params_invalid {
        for (i, (name, what)) in LENGTHS.iter().enumerate() {
            if !length_seen[i] {
                errors.at(
                    Span::call_site(),
                    format!(
                        "missing `{name} = ...`: {what} (a number; all seven lengths a1, a2, \
                         b, c1, c2, c3, c4 are needed, in one unit), or `params = runtime`"
                    ),
                );
            }
        }
    }
    let lanes = lanes.finish(errors);
    Some(OpwAttr {
        order: order_key.value,
        lanes,
        tracked: tracked.unwrap_or(false),
        runtime,
        lengths,
        offsets,
        signs,
    })
}

/// The arm of a constant-parameter attribute, checked by `OpwArm::new`, its errors
/// spanned on the values concerned.
fn check_arm(attr: &OpwAttr, errors: &mut Errors) -> Option<OpwArm<f64>> {
    let l: Vec<f64> = attr
        .lengths
        .iter()
        .map(|g| g.as_ref().map(|g| g.0))
        .collect::<Option<_>>()?;
    let params = OpwParameters {
        a1: l[0],
        a2: l[1],
        b: l[2],
        c1: l[3],
        c2: l[4],
        c3: l[5],
        c4: l[6],
    };
    let offsets = attr.offsets.as_ref().map_or([0.0; 6], |o| o.value);
    let signs = attr.signs.as_ref().map_or([1; 6], |s| s.value);
    let mut at = |i: usize, msg: String| match attr.lengths.get(i).and_then(Option::as_ref) {
        Some((_, tokens)) => errors.spanned(tokens, msg),
        None => errors.at(Span::call_site(), msg),
    };
    match OpwArm::new(params, offsets, signs) {
        Ok(arm) => Some(arm),
        Err(e) => {
            match &e {
                OpwError::NonPositiveC2 { c2, min } => at(
                    4,
                    format!(
                        "c2 = {c2} must be positive (at least {min:.2e}, 1e-9 of the sum of the \
                         lengths): it is the length from joint 2 to joint 3"
                    ),
                ),
                OpwError::ZeroForearm { a2, c3, min } => {
                    for i in [1, 5] {
                        at(
                            i,
                            format!(
                                "a2 = {a2}, c3 = {c3}: the distance sqrt(a2^2 + c3^2) from \
                                 joint 3 to the wrist centre must be positive (at least \
                                 {min:.2e}, 1e-9 of the sum of the lengths)"
                            ),
                        );
                    }
                }
                OpwError::NotFinite { parameter } => {
                    let i = match parameter {
                        OpwParameter::A1 => 0,
                        OpwParameter::A2 => 1,
                        OpwParameter::B => 2,
                        OpwParameter::C1 => 3,
                        OpwParameter::C2 => 4,
                        OpwParameter::C3 => 5,
                        _ => 6,
                    };
                    at(i, e.to_string());
                }
                OpwError::BadSignCorrection { .. } => at(7, e.to_string()),
                OpwError::TooLong { .. } => {
                    // On the longest length.
                    let l = [
                        params.a1, params.a2, params.b, params.c1, params.c2, params.c3, params.c4,
                    ];
                    let i = (0..7).fold(0, |m, i| if l[i].abs() > l[m].abs() { i } else { m });
                    at(i, e.to_string())
                }
            }
            None
        }
    }
}

/// `#[opw(...)]` on a struct: the struct plus an `impl` with the OPW kernels.
pub fn opw(attr: TokenStream, item: TokenStream) -> TokenStream {
    let mut errors = Errors::default();
    let item: syn::ItemStruct = match syn::parse2(item.clone()) {
        Ok(s) => s,
        Err(_) => {
            return syn::Error::new_spanned(
                &item,
                "`#[opw]` goes on a struct that names the robot, e.g. `pub struct Kr6;`",
            )
            .to_compile_error();
        }
    };
    if !item.generics.params.is_empty() {
        errors.spanned(
            &item.generics,
            "the robot struct of `#[opw]` cannot be generic: the kernels are `f64` code for \
             one order",
        );
    }
    let attr = parse_attr(attr, &mut errors);
    let arm = match &attr {
        Some(a) if !a.runtime && errors.is_empty() => check_arm(a, &mut errors),
        _ => None,
    };
    let (Some(attr), true) = (attr, errors.is_empty()) else {
        let e = errors.to_compile_errors();
        return quote!(#item #e);
    };
    let internal = |what: &str| {
        let e = syn::Error::new(
            Span::call_site(),
            format!("internal error of #[opw]: {what}, but no error reported"),
        )
        .to_compile_error();
        quote!(#item #e)
    };
    let Some(order) = attr.order else {
        return internal("no order");
    };
    let axes = match (attr.runtime, arm) {
        (true, _) => Axes::OpwRuntime,
        (false, Some(arm)) => Axes::Opw(arm),
        (false, None) => return internal("no arm"),
    };
    let spec = KernelSpec {
        name: item.ident.to_string(),
        order: order.value,
        axes,
        scalar: ScalarType::F64,
    };
    let options = hmd_codegen::EmitOptions {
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
    let body = opw_impl(&item.ident, &spec, &kernels, attr.tracked);
    quote!(#item #body)
}

fn f64_tokens(x: f64) -> TokenStream {
    let s = format!("{:?}", x.abs());
    let l: proc_macro2::Literal = s.parse().expect("a float literal");
    if x.is_sign_negative() {
        quote!((-#l))
    } else {
        quote!(#l)
    }
}

/// The `impl` block and hidden kernel module of an OPW arm.
fn opw_impl(
    name: &syn::Ident,
    spec: &KernelSpec,
    kernels: &TokenStream,
    tracked: bool,
) -> TokenStream {
    let k = spec.k();
    let (kk, order) = (lit(k), lit(spec.order));
    let ik_sig = KernelKind::Ik.signature_for(k, &spec.axes, spec.scalar);
    let fk_sig = KernelKind::Fk.signature_for(k, &spec.axes, spec.scalar);
    let err_sig = KernelKind::IkError.signature_for(k, &spec.axes, spec.scalar);
    let len = |sig: &Signature, name: &str| lit(sig.param(name).map_or(0, |p| p.len()));
    let (target_len, joints_len, fk_len, status_len) = (
        len(&ik_sig, "target"),
        len(&ik_sig, "joints"),
        len(&fk_sig, "joints"),
        len(&ik_sig, "status"),
    );
    let (ik_params, ik_args) = (ik_sig.rust_params(), ik_sig.rust_args());
    let (fk_params, fk_args) = (fk_sig.rust_params(), fk_sig.rust_args());
    let (err_params, err_args) = (err_sig.rust_params(), err_sig.rust_args());
    let module = format_ident!("__hmd_opw_{}", name);
    let rt = quote!(::hmd_runtime);
    let tracked_sig = KernelKind::IkTracked.signature_for(k, &spec.axes, spec.scalar);
    let mut batched = vec![&ik_sig, &fk_sig, &err_sig];
    if tracked {
        batched.push(&tracked_sig);
    }
    let batch = crate::expand::batch_wrappers(&batched, &module);
    let hmd = quote!(#rt::Hmd<f64, #kk>);
    let tensor = quote!(#rt::DualTensor<f64, #kk>);
    let runtime = spec.axes == Axes::OpwRuntime;
    // Typed functions of a runtime-parameter arm take the arm first.
    let (arm_param, arm_arg, params_arg) = if runtime {
        (
            quote!(arm: &#rt::OpwArm<f64>,),
            quote!(arm,),
            quote!(&Self::params_flat(arm),),
        )
    } else {
        (quote!(), quote!(), quote!())
    };
    let constants = match &spec.axes {
        Axes::Opw(arm) => {
            let p = arm.parameters();
            let l = [p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4].map(f64_tokens);
            let [a1, a2, b, c1, c2, c3, c4] = &l;
            let offsets = arm.offsets().map(f64_tokens);
            let signs = arm.sign_corrections().map(|s| {
                let s = proc_macro2::Literal::i8_unsuffixed(s as i8);
                quote!(#s)
            });
            let signs_f = arm.sign_corrections().map(f64_tokens);
            quote! {
                /// The seven lengths, checked at compile time by `OpwArm::new`.
                pub const PARAMETERS: #rt::OpwParameters<f64> = #rt::OpwParameters {
                    a1: #a1, a2: #a2, b: #b, c1: #c1, c2: #c2, c3: #c3, c4: #c4,
                };
                /// The joint offsets, wrapped into (-pi, pi] (`q = sign * joint - offset`).
                pub const OFFSETS: [f64; 6] = [#(#offsets),*];
                /// The sign corrections, +1 or -1.
                pub const SIGN_CORRECTIONS: [i8; 6] = [#(#signs),*];

                /// The arm as a runtime `OpwArm` (for comparison with the generic kernel).
                pub fn arm() -> #rt::OpwArm<f64> {
                    #rt::OpwArm::new_unchecked(Self::PARAMETERS, Self::OFFSETS, [#(#signs_f),*])
                }
            }
        }
        _ => quote! {
            /// Length of the flat runtime parameters.
            pub const PARAMS_LEN: usize = 19;

            /// The flat runtime parameters `[a1, a2, b, c1, c2, c3, c4, offset[6],
            /// sign_correction[6]]` of an arm (build it with `OpwArm::new`, which checks
            /// it: the kernels do not).
            pub fn params_flat(arm: &#rt::OpwArm<f64>) -> [f64; 19] {
                let p = arm.parameters();
                let o = arm.offsets();
                let s = arm.sign_corrections();
                [
                    p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4,
                    o[0], o[1], o[2], o[3], o[4], o[5],
                    s[0], s[1], s[2], s[3], s[4], s[5],
                ]
            }

            /// The conditions of `OpwArm::new` on flat runtime parameters, compiled
            /// (`hmd_runtime::opw_params_flags`): `flags[0]` is
            /// `hmd_runtime::OPW_PARAMS_VALID` (15) when all 19 values are finite and the
            /// lengths' magnitudes sum to at most 1e50 (1), c2 (2) and sqrt(a2^2 + c3^2) (4)
            /// exceed 1e-9 of the lengths' sum and the sign corrections are +1 or -1 (8); a
            /// bit not set says which fails. The IK tests the last three: where they fail no
            /// branch is valid.
            pub fn check_params_flat(params: &[f64; 19], flags: &mut [u32; 1]) {
                #module::check_params_flat(params, flags)
            }
        },
    };
    let mut target_reads = Vec::new();
    reads(quote!(target), &Ty::Tensor, k, &mut target_reads);
    let mut fk_reads = Vec::new();
    for j in 0..6 {
        let j = lit(j);
        for c in 0..k {
            let c = lit(c);
            fk_reads.push(quote!(joints[#j].re.c[#c]));
        }
    }
    let zeros: Vec<TokenStream> = (0..k).map(|_| quote!(0.0)).collect();
    let branches: Vec<TokenStream> = (0..8)
        .map(|b| {
            let js = (0..6).map(|j| {
                let cs = (0..k).map(|c| lit((b * 6 + j) * k + c));
                quote!(#rt::Hmd::<f64, #kk> {
                    re: #rt::Multidual { c: [#(joints[#cs]),*] },
                    du: #rt::Multidual { c: [#(#zeros),*] },
                })
            });
            quote!([#(#js),*])
        })
        .collect();
    let statuses: Vec<TokenStream> = (0..8)
        .map(|b| {
            let b = lit(b);
            quote!(#rt::Status(status[#b]))
        })
        .collect();
    let solution = (0..8).map(|b| {
        let b = lit(b);
        quote!(#rt::OpwBranch {
            joints: joints[#b],
            status: status[#b],
            error_estimate: estimates[#b],
            fk_residual: #rt::residual(&Self::fk(#arm_arg &joints[#b]), target.tensor()),
        })
    });
    let target_out = format_ident!("target");
    let fk_result = build(&target_out, &Ty::Tensor, k, &mut 0);
    let tracked_fns = if tracked {
        let (params, args) = (tracked_sig.rust_params(), tracked_sig.rust_args());
        let tracked_solution = (0..8).map(|b| {
            let b = lit(b);
            quote!(#rt::OpwBranch {
                joints: joints[#b],
                status: status[#b],
                error_estimate: error[#b],
                fk_residual: #rt::residual(&Self::fk(#arm_arg &joints[#b]), target.tensor()),
            })
        });
        quote! {
            /// The inverse with a running error bound (`tracked = true`;
            /// `hmd_runtime::OpwArm::inverse_tracked_raw`): the joints of `ik_flat`, their
            /// status words decided on the bound (fewer accurate branches rejected than by
            /// `ik_flat`'s conditioning rule), and per branch slot (8) the bound on the
            /// relative error of the least accurate joint coefficient (at most 1e-9 on a
            /// valid branch; infinite where the slot is not valid by the measures). About 4.5
            /// times the operations of `ik_flat`.
            #[inline]
            pub fn ik_tracked_flat(#params) {
                #module::ik_tracked_flat(#args)
            }

            /// Inverse kinematics on a validated hyper-state with the running error bound,
            /// like `OpwArm::inverse_tracked`: the 8 branches with the status decided on the
            /// bound, the bound as error estimate, and the forward-kinematics residual (by
            /// the generated FK).
            pub fn ik_tracked(#arm_param target: &#rt::HyperState<#kk>) -> #rt::OpwSolution<#kk> {
                let flat: [f64; #target_len] = {
                    let target = target.tensor();
                    [#(#target_reads),*]
                };
                let mut joints = [0.0f64; #joints_len];
                let mut status = [0u32; #status_len];
                let mut error = [0.0f64; #status_len];
                Self::ik_tracked_flat(#params_arg &flat, &mut joints, &mut status, &mut error);
                let joints: [[#hmd; 6]; 8] = [#(#branches),*];
                let status = [#(#statuses),*];
                #rt::OpwSolution { branches: [#(#tracked_solution),*] }
            }
        }
    } else {
        quote!()
    };
    let ik_doc = if runtime {
        "Inverse kinematics for run-time `params` (`params_flat`), flat layout: target 9 x 2K \
         row major, joints 8 branches x 6 joints x K angle coefficients (slot = 4 shoulder + \
         2 elbow + wrist, as `hmd_runtime::OpwArm`), one status word per branch. \
         Straight-line, branch-free, allocation-free."
    } else {
        "Inverse kinematics, flat layout: target 9 x 2K row major, joints 8 branches x 6 \
         joints x K angle coefficients (slot = 4 shoulder + 2 elbow + wrist, as \
         `hmd_runtime::OpwArm`), one status word per branch. Straight-line, branch-free, \
         allocation-free."
    };
    let fk_doc = if runtime {
        "Forward kinematics for run-time `params`, flat layout: joints 6 x K angle \
         coefficients, target 9 x 2K row major."
    } else {
        "Forward kinematics, flat layout: joints 6 x K angle coefficients, target 9 x 2K row \
         major."
    };
    quote! {
        #[doc(hidden)]
        #[allow(non_snake_case, clippy::all)]
        mod #module {
            #kernels
        }

        // The folded constants (an offset of -pi/2 as a literal) are not approximations.
        #[allow(clippy::approx_constant)]
        impl #name {
            /// The order n: the highest time derivative carried.
            pub const ORDER: usize = #order;
            /// The number of Taylor coefficients K = n + 1.
            pub const K: usize = #kk;
            /// Length of a flat target (9 x 2K).
            pub const TARGET_LEN: usize = #target_len;
            /// Length of the flat IK output (8 branches x 6 joints x K).
            pub const JOINTS_LEN: usize = #joints_len;
            /// Length of the flat IK status (8 words).
            pub const STATUS_LEN: usize = #status_len;
            /// Length of flat FK input joints (6 x K).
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

            /// The IK's error estimate per branch slot (8), compiled
            /// (`hmd_runtime::OpwArm::error_estimates_raw`): the estimated relative error of
            /// the slot's least accurate joint coefficient, from the order-0 conditioning
            /// measures, the quantity its status bits are decided on (at most 1e-9 on a
            /// valid branch; infinite where unreachable, singular or the target is not
            /// finite). A slot that is not FINITE in `ik_flat`'s status is not valid
            /// whatever its estimate (`ik` makes it infinite).
            #[inline]
            pub fn ik_error_flat(#err_params) {
                #module::ik_error_flat(#err_args)
            }

            #(#batch)*

            #tracked_fns

            /// Inverse kinematics on the runtime's types: the 8 branches' joint hyper-states
            /// (`du` zero) in the slots of `hmd_runtime::OpwArm`, with their status words.
            pub fn ik_raw(#arm_param target: &#tensor) -> ([[#hmd; 6]; 8], [#rt::Status; 8]) {
                let flat: [f64; #target_len] = [#(#target_reads),*];
                let mut joints = [0.0f64; #joints_len];
                let mut status = [0u32; #status_len];
                Self::ik_flat(#params_arg &flat, &mut joints, &mut status);
                ([#(#branches),*], [#(#statuses),*])
            }

            /// Inverse kinematics on a validated hyper-state, like `OpwArm::inverse`: the 8
            /// branches with status, error estimate (`ik_error_flat`, infinite where the
            /// branch is not FINITE) and forward-kinematics residual (by the generated FK).
            pub fn ik(#arm_param target: &#rt::HyperState<#kk>) -> #rt::OpwSolution<#kk> {
                let (joints, status) = Self::ik_raw(#arm_arg target.tensor());
                let flat: [f64; #target_len] = {
                    let target = target.tensor();
                    [#(#target_reads),*]
                };
                let mut error = [0.0f64; #status_len];
                Self::ik_error_flat(#params_arg &flat, &mut error);
                let estimates = #rt::opw_branch_error_estimates(&error, &status);
                #rt::OpwSolution { branches: [#(#solution),*] }
            }

            /// Forward kinematics on the runtime's types: the flange's HMD tensor of six
            /// joint hyper-states (their angles; revolute joints).
            pub fn fk(#arm_param joints: &[#hmd; 6]) -> #tensor {
                let flat: [f64; #fk_len] = [#(#fk_reads),*];
                let mut target = [0.0f64; #target_len];
                Self::fk_flat(#params_arg &flat, &mut target);
                #fk_result
            }
        }
    }
}
