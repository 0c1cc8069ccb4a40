//! Fuzzing the macro parsers (issue 10, part 6): random attribute token streams for
//! `#[chain3c(...)]` and `#[kernel(...)]`, built from the macros' own keys and values plus
//! noise, lexed with `syn::parse_str` and expanded through the same functions the proc
//! macros call. No panic; a rejected input expands to `compile_error!`. Cases:
//! `FUZZ_CASES` (default 64; the expansions trace kernels, so each case costs more than a
//! file parse).

use proc_macro2::TokenStream;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use quote::quote;

fn runner() -> TestRunner {
    let cases = std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64);
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    })
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-2.0f64..2.0).prop_map(|x| format!("{x:?}")),
        1 => prop::sample::select(vec![
            "0", "1", "-1", "1e300", "-1e300", "1e400", "f64::NAN", "f64::INFINITY", "1.0f32",
            "0x1", "'a'", "\"1\"", "x", "(1.0)", "-(1.0)", "--1.0", "1.0 / 0.0", "[]",
        ])
        .prop_map(String::from),
    ]
}

fn vec3() -> impl Strategy<Value = String> {
    prop::collection::vec(number(), 0..5).prop_map(|v| format!("[{}]", v.join(", ")))
}

fn entry() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => (vec3(), vec3(), prop::sample::select(vec!["moment", "point", "axis", "moment"]))
            .prop_map(|(d, m, k)| format!("joint(direction = {d}, {k} = {m})")),
        1 => vec3().prop_map(|d| format!("joint(direction = {d})")),
        2 => prop::sample::select(vec![
            "order = 0", "order = 1", "order = 2", "order = 11", "order = -1", "order = 1.5",
            "order = \"2\"", "order = 99999999999999999999", "order", "order = 1, order = 2",
            "axes = runtime", "axes = constant", "axes = 3", "name = x", "joint", "joint()",
            "joint(direction)", "= =", ",", "#", "joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0], moment = [0.0, 0.0, 1.0])",
        ])
        .prop_map(String::from),
    ]
}

fn attr() -> impl Strategy<Value = String> {
    prop::collection::vec(entry(), 0..6).prop_map(|e| e.join(", "))
}

fn lex(text: &str) -> Option<TokenStream> {
    syn::parse_str::<TokenStream>(text).ok()
}

#[test]
fn fuzz_chain3c_attributes() {
    let lexed = std::cell::Cell::new(0u32);
    runner()
        .run(&attr(), |text| {
            if let Some(tokens) = lex(&text) {
                lexed.set(lexed.get() + 1);
                let out = crate::expand::chain3c(
                    tokens,
                    quote!(
                        pub struct Arm;
                    ),
                );
                // Either an expansion with the struct, or errors only.
                let s = out.to_string();
                prop_assert!(
                    s.contains("Arm") || s.contains("compile_error"),
                    "{text}: {s}"
                );
            }
            Ok(())
        })
        .unwrap();
    assert!(lexed.get() > 0);
}

#[test]
fn fuzz_kernel_attributes() {
    let attrs = prop_oneof![
        Just(String::new()),
        (0usize..13).prop_map(|n| format!("order = {n}")),
        entry(),
    ];
    let bodies = prop::sample::select(vec![
        "fn f(x: Hmd) -> Hmd { x * x }",
        "fn f(x: Hmd) -> Hmd { x.sin() / x }",
        "fn f(x: Hmd, y: Hmd) -> (Hmd, Hmd) { (x + y, x - y) }",
        "fn f(v: DualVector) -> Hmd { v.dot(&v) }",
        "fn f(x: Hmd) -> Hmd { let y = x; y.sqrt() }",
        "fn f(x: Hmd) -> Hmd { if x { x } else { x } }",
        "fn f(x: f64) -> f64 { x }",
        "fn f(x: Hmd) -> Hmd { loop {} }",
        "fn f<T>(x: T) -> T { x }",
        "fn f(x: Hmd) -> Hmd { x.atan2(x).exp() }",
        "fn f() {}",
        "struct S;",
    ]);
    runner()
        .run(&(attrs, bodies), |(a, body)| {
            if let (Some(attr), Some(item)) = (lex(&a), lex(body)) {
                let _ = crate::expand::kernel(attr, item);
            }
            Ok(())
        })
        .unwrap();
}
