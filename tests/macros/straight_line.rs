//! The expansion is straight-line: the tokens `hmd_codegen::rust_kernels` produces for the
//! order-3 paper arm (exactly what `#[chain3c]` puts into its hidden module) contain no
//! branch, loop, heap type, macro, and no call other than scalar math in its single-call
//! kernel bodies (`*_flat_body`); the dispatchers `*_flat` only test the CPU's level and
//! call the body or its `#[target_feature]` copy; the `_many` batch entry points beside
//! them loop over the items by design.

use hmd_codegen::{Axes, KernelSpec};
use hmd_runtime::Line;
use hmd_test_kit::straight_line::token_violations;
use proc_macro2::TokenStream;

/// Everything in `tokens` that is not straight-line code (the test kit's scan).
fn check(tokens: TokenStream, violations: &mut Vec<String>) {
    violations.extend(token_violations(tokens));
}

/// A single call's run-time dispatcher (`ik_flat` over `__ik_flat_body` and its
/// `#[target_feature]` copy `__ik_flat_v3`): nothing but the level test and the calls.
fn check_dispatcher(f: &syn::ItemFn, name: &str, violations: &mut Vec<String>) {
    let allowed = hmd_test_kit::straight_line::dispatcher_allowed(name);
    let found = token_violations(quote::ToTokens::to_token_stream(&f.block));
    assert!(
        found.iter().any(|v| v == &allowed[5]),
        "{name} calls its body: {found:?}"
    );
    violations.extend(found.into_iter().filter(|v| !allowed.contains(v)));
}

fn paper_lines() -> [Line<f64>; 3] {
    let s = core::f64::consts::FRAC_1_SQRT_2;
    [
        Line::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]).unwrap(),
        Line::new([s, 0.0, s], [0.5 * s, 0.0, -0.5 * s]).unwrap(),
        Line::new([-s, -s, 0.0], [1.0, -1.0, 0.0]).unwrap(),
    ]
}

fn assert_straight_line(spec: &KernelSpec) {
    let tokens = hmd_codegen::rust_kernels(spec).expect("kernels generate");
    let text = tokens.to_string();
    assert!(text.contains("fn ik_flat") && text.contains("fn fk_flat"));
    // Literal array lengths in the signatures (K = 4).
    assert!(
        text.contains("target : & [f64 ; 72]"),
        "{}",
        &text[..400.min(text.len())]
    );
    assert!(text.contains("joints : & mut [f64 ; 48]"));
    assert!(text.contains("status : & mut [u32 ; 2]"));
    let file: syn::File = syn::parse2(tokens).expect("the kernels parse as Rust");
    let mut violations = Vec::new();
    let (mut single, mut batch) = (0, 0);
    for item in &file.items {
        if let syn::Item::Fn(f) = item {
            let name = f.sig.ident.to_string();
            if name.ends_with("_flat_body") {
                single += 1;
                check(quote::ToTokens::to_token_stream(&f.block), &mut violations);
            } else if name == "check_axes_flat" || name == "check_params_flat" {
                // Tiny and not dispatched: straight-line itself.
                single += 1;
                check(quote::ToTokens::to_token_stream(&f.block), &mut violations);
            } else if name.ends_with("_flat") {
                check_dispatcher(f, &name, &mut violations);
            } else if name.ends_with("_many") {
                batch += 1;
            }
        }
    }
    assert!(
        single >= 3 && batch >= 3,
        "{single} single-call, {batch} batch kernels"
    );
    assert!(violations.is_empty(), "not straight-line: {violations:?}");
}

#[test]
fn constant_axes_kernels_are_straight_line() {
    assert_straight_line(&KernelSpec {
        name: "PaperArm".into(),
        order: 3,
        axes: Axes::Constant(paper_lines()),
        scalar: hmd_codegen::ScalarType::F64,
    });
}

#[test]
fn runtime_axes_kernels_are_straight_line() {
    assert_straight_line(&KernelSpec {
        name: "Calibrated".into(),
        order: 3,
        axes: Axes::Runtime,
        scalar: hmd_codegen::ScalarType::F64,
    });
}

#[test]
fn the_checker_catches_branches_loops_allocations_and_calls() {
    for (src, what) in [
        (
            "fn f(x: &[f64; 1]) { let t0: f64 = if x[0] > 0.0 { 1.0 } else { 2.0 }; }",
            "`if`",
        ),
        ("fn f() { for i in 0..3 {} }", "`for`"),
        ("fn f() { let v = Vec::new(); }", "`Vec`"),
        ("fn f() { let b = Box::new(1.0); }", "`Box`"),
        ("fn f(x: f64) { let y = helper(x); }", "call of `helper`"),
        ("fn f(x: f64) { let y = x.powf(2.0); }", "call of `powf`"),
    ] {
        let mut v = Vec::new();
        check(src.parse().unwrap(), &mut v);
        assert!(v.iter().any(|s| s == what), "{src}: {v:?}");
    }
    let mut v = Vec::new();
    check(
        "fn f(x: f64) { let y = f64::sqrt(x) * f64::atan2(x, 1.0); }"
            .parse()
            .unwrap(),
        &mut v,
    );
    assert!(v.is_empty(), "{v:?}");
}

/// The OPW kernels (constant or runtime parameters) at order 3: literal lengths, every
/// single-call kernel straight-line, the batch entry points beside them.
fn assert_opw_straight_line(axes: Axes) {
    let spec = KernelSpec {
        name: "Kuka".into(),
        order: 3,
        axes,
        scalar: hmd_codegen::ScalarType::F64,
    };
    let tokens = hmd_codegen::rust_kernels(&spec).expect("kernels generate");
    let text = tokens.to_string();
    assert!(text.contains("target : & [f64 ; 72]"));
    assert!(text.contains("joints : & mut [f64 ; 192]"));
    assert!(text.contains("status : & mut [u32 ; 8]"));
    assert!(text.contains("joints : & [f64 ; 24]"));
    assert!(text.contains("error : & mut [f64 ; 8]"));
    if axes == Axes::OpwRuntime {
        assert!(text.contains("params : & [f64 ; 19]"));
    }
    let file: syn::File = syn::parse2(tokens).expect("the kernels parse as Rust");
    let mut violations = Vec::new();
    let (mut single, mut batch) = (0, 0);
    for item in &file.items {
        if let syn::Item::Fn(f) = item {
            let name = f.sig.ident.to_string();
            if name.ends_with("_flat_body") {
                single += 1;
                check(quote::ToTokens::to_token_stream(&f.block), &mut violations);
            } else if name == "check_axes_flat" || name == "check_params_flat" {
                // Tiny and not dispatched: straight-line itself.
                single += 1;
                check(quote::ToTokens::to_token_stream(&f.block), &mut violations);
            } else if name.ends_with("_flat") {
                check_dispatcher(f, &name, &mut violations);
            } else if name.ends_with("_many") {
                batch += 1;
            }
        }
    }
    // ik, fk, ik_error, and with runtime parameters check_params (not batched).
    let singles = if axes == Axes::OpwRuntime { 4 } else { 3 };
    assert!(
        single == singles && batch == 3,
        "{single} single-call, {batch} batch kernels"
    );
    assert!(violations.is_empty(), "not straight-line: {violations:?}");
}

fn kuka() -> hmd_runtime::OpwArm<f64> {
    hmd_runtime::OpwArm::new(
        hmd_runtime::OpwParameters {
            a1: 0.025,
            a2: -0.035,
            b: 0.0,
            c1: 0.400,
            c2: 0.315,
            c3: 0.365,
            c4: 0.080,
        },
        [0.0, -core::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        [-1, 1, 1, -1, 1, -1],
    )
    .unwrap()
}

#[test]
fn opw_kernels_are_straight_line() {
    assert_opw_straight_line(Axes::Opw(kuka()));
    assert_opw_straight_line(Axes::OpwRuntime);
}
