//! Unit tests of the expansion on `proc_macro2` tokens: the macros' own output is
//! straight-line, and the interpreter computes what the runtime computes.

use crate::errors::Errors;
use crate::interp::{Interp, Value};
use hmd_runtime::{DualVector, Hmd};
use hmd_test_kit::straight_line::{scan_tokens, Scan};
use proc_macro2::TokenStream;
use quote::{quote, ToTokens};

/// Control flow, heap types, macros, closures, and (with `strict`) calls other than
/// scalar math found in `tokens` (the test kit's scan).
fn violations(tokens: TokenStream, strict: bool, out: &mut Vec<String>) {
    out.extend(scan_tokens(
        tokens,
        Scan {
            calls: strict,
            closures: true,
        },
    ));
}

/// The body of the item `fn name` inside `file`, searched recursively.
fn find_fn(items: &[syn::Item], name: &str) -> Option<syn::ItemFn> {
    for item in items {
        match item {
            syn::Item::Fn(f) if f.sig.ident == name => return Some(f.clone()),
            syn::Item::Fn(f) => {
                let inner: Vec<syn::Item> = f
                    .block
                    .stmts
                    .iter()
                    .filter_map(|s| match s {
                        syn::Stmt::Item(i) => Some(i.clone()),
                        _ => None,
                    })
                    .collect();
                if let Some(f) = find_fn(&inner, name) {
                    return Some(f);
                }
            }
            syn::Item::Mod(m) => {
                if let Some((_, items)) = &m.content {
                    if let Some(f) = find_fn(items, name) {
                        return Some(f);
                    }
                }
            }
            _ => {}
        }
    }
    None
}

fn paper_arm() -> TokenStream {
    crate::expand::chain3c(
        quote!(
            order = 3,
            joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
            joint(
                direction = [0.7071067811865476, 0.0, 0.7071067811865476],
                moment = [0.35355339059327373, 0.0, -0.35355339059327373]
            ),
            joint(
                direction = [-0.7071067811865476, -0.7071067811865476, 0.0],
                point = [0.0, 0.0, 1.4142135623730951]
            ),
        ),
        quote!(
            pub struct PaperArm;
        ),
    )
}

#[test]
fn chain3c_expansion_is_straight_line() {
    let tokens = paper_arm();
    let file: syn::File = syn::parse2(tokens.clone()).expect("expansion parses");
    // The kernels in the hidden module: nothing but scalar math.
    for name in ["__ik_flat_body", "__fk_flat_body"] {
        let f = find_fn(&file.items, name).expect("kernel present");
        let body = f.block.to_token_stream();
        let mut v = Vec::new();
        violations(body, true, &mut v);
        assert!(v.is_empty(), "{name}: {v:?}");
    }
    check_dispatchers(&file, &["ik_flat", "fk_flat", "ik_error_flat"]);
    // The sequential batches: the lanes' dispatch (per width: the level test, the loop
    // over blocks, the call of the block, return), then the loop over the single call.
    for name in ["ik_many", "fk_many", "ik_error_many"] {
        let f = find_fn(&file.items, name).expect("batch present");
        let mut v = Vec::new();
        violations(f.block.to_token_stream(), false, &mut v);
        let width = ["`if`", "`for`", "`unsafe`", "`return`"];
        assert_eq!(v, [&width[..], &width[..], &["`for`"]].concat(), "{name}");
    }
    check_lanes(&file, &["ik_flat", "fk_flat", "ik_error_flat"]);
    // The whole expansion (typed wrappers included) but the batches: no control flow,
    // heap, closures.
    let mut v = Vec::new();
    violations(without_batches(&file), false, &mut v);
    assert!(v.is_empty(), "expansion: {v:?}");
    let text = tokens.to_string();
    assert!(text.contains("pub const ORDER : usize = 3"));
    assert!(text
        .contains("target : & [f64 ; 72] , joints : & mut [f64 ; 48] , status : & mut [u32 ; 2]"));
}

#[test]
fn runtime_axes_expansion_takes_the_lines() {
    let tokens = crate::expand::chain3c(
        quote!(order = 1, axes = runtime),
        quote!(
            struct Robot;
        ),
    );
    let text = tokens.to_string();
    assert!(
        text.contains("axes : & [f64 ; 18] , target : & [f64 ; 36]"),
        "{text}"
    );
    assert!(text.contains("lines : & [:: hmd_runtime :: Line < f64 > ; 3]"));
    assert!(text.contains("pub fn ik_many (axes : & [f64 ; 18] , targets : & [[f64 ; 36]]"));
    let file: syn::File = syn::parse2(tokens).expect("expansion parses");
    let mut v = Vec::new();
    violations(without_batches(&file), false, &mut v);
    assert!(v.is_empty(), "{v:?}");
}

/// The lanes bodies of the named kernels (`__ik_flat_lanes8`, `__ik_flat_lanes4`):
/// straight-line (no control flow, heap, `unsafe`, closures or macros), each statement
/// an assignment of a `v::` vector operation or a store.
fn check_lanes(file: &syn::File, names: &[&str]) {
    for name in names {
        for width in [8, 4] {
            let lanes = format!("__{name}_lanes{width}");
            let f = find_fn(&file.items, &lanes).unwrap_or_else(|| panic!("{lanes} present"));
            let mut v = Vec::new();
            violations(f.block.to_token_stream(), false, &mut v);
            assert!(v.is_empty(), "{lanes}: {v:?}");
            let text = f.block.to_token_stream().to_string();
            assert!(text.contains("v :: mul ("), "{lanes} computes on lanes");
        }
    }
}

/// Each named run-time dispatcher only tests the CPU level and calls its body or the
/// body's `#[target_feature]` copy.
fn check_dispatchers(file: &syn::File, names: &[&str]) {
    for name in names {
        let f = find_fn(&file.items, name).expect("dispatcher present");
        let mut v = Vec::new();
        violations(f.block.to_token_stream(), true, &mut v);
        let allowed = hmd_test_kit::straight_line::dispatcher_allowed(name);
        assert!(v.contains(&allowed[5]), "{name} calls its body: {v:?}");
        let other: Vec<_> = v.iter().filter(|x| !allowed.contains(x)).collect();
        assert!(other.is_empty(), "{name}: {other:?}");
    }
}

/// The expansion without the batch functions (`*_many`, `*_many_par`: a loop, and scoped
/// threads).
fn without_batches(file: &syn::File) -> TokenStream {
    without_batches_of(file, 3)
}

/// [`without_batches`] for an expansion with `kinds` batched kernel kinds.
fn without_batches_of(file: &syn::File, kinds: usize) -> TokenStream {
    fn keep(name: &syn::Ident) -> bool {
        let n = name.to_string();
        !(n.ends_with("_many") || n.ends_with("_many_par"))
    }
    // The lanes bodies (checked by `check_lanes`) and the blocks that transpose the items
    // into lanes (loops, like the batches).
    fn lanes_or_block(name: &syn::Ident) -> bool {
        let n = name.to_string();
        n.starts_with("__") && (n.contains("_lanes") || n.contains("_block"))
    }
    // The kernel module's run-time dispatchers (`ik_flat` over `__ik_flat_body` and its
    // `#[target_feature]` copy): checked by `check_dispatchers`.
    fn dispatcher(name: &syn::Ident) -> bool {
        let n = name.to_string();
        n.ends_with("_flat") && n != "check_axes_flat" && n != "check_params_flat"
    }
    // The `_many_par` functions are wrapped in `::hmd_runtime::__if_std! { .. }`.
    fn if_std(mac: &syn::Macro) -> bool {
        mac.path
            .segments
            .last()
            .is_some_and(|s| s.ident == "__if_std")
            && mac.tokens.to_string().contains("_many_par")
    }
    let mut file = file.clone();
    let (mut removed, mut dispatchers, mut lanes) = (0, 0, 0);
    for item in &mut file.items {
        match item {
            syn::Item::Mod(m) => {
                if let Some((_, items)) = &mut m.content {
                    let before = items.len();
                    items.retain(|i| match i {
                        syn::Item::Fn(f) if dispatcher(&f.sig.ident) => {
                            dispatchers += 1;
                            false
                        }
                        syn::Item::Fn(f) if lanes_or_block(&f.sig.ident) => {
                            lanes += 1;
                            false
                        }
                        syn::Item::Fn(f) => keep(&f.sig.ident),
                        syn::Item::Macro(m) => !if_std(&m.mac),
                        _ => true,
                    });
                    removed += before - items.len();
                }
            }
            syn::Item::Impl(im) => {
                let before = im.items.len();
                im.items.retain(|i| match i {
                    syn::ImplItem::Fn(f) => keep(&f.sig.ident),
                    syn::ImplItem::Macro(m) => !if_std(&m.mac),
                    _ => true,
                });
                removed += before - im.items.len();
            }
            _ => {}
        }
    }
    // kinds x (many, many_par) in the kernel module and in the impl; one dispatcher per
    // kind in the module.
    assert_eq!(
        removed - dispatchers - lanes,
        4 * kinds,
        "batch functions found"
    );
    // Per kind: a lanes body and a block for each of the 2 widths.
    assert_eq!(lanes, 4 * kinds, "lanes functions found");
    assert_eq!(dispatchers, kinds, "dispatchers found");
    file.to_token_stream()
}

#[test]
fn kernel_expansion_is_straight_line() {
    let tokens = crate::expand::kernel(
        quote!(order = 3),
        quote!(
            /// Doc comments are kept.
            pub fn f(a: Hmd, v: &DualVector, t: DualTensor, l: &Line, s: f64) -> (Hmd, DualTensor) {
                let x = sin(a) * sqrt(a * a + 1.0) / atan2(a, 2.0);
                let u = cross(v, t * v) * x;
                (
                    dot(u, v) + triple(v, u, to_vector(l)) * s,
                    screw(l, x) * outer(u, v),
                )
            }
        ),
    );
    let text = tokens.to_string();
    assert!(text.contains("Doc comments are kept"));
    assert!(
        text.contains("pub fn f (a : :: hmd_runtime :: Hmd < f64 , 4 >"),
        "{text}"
    );
    let file: syn::File = syn::parse2(tokens.clone()).expect("expansion parses");
    let inner = find_fn(&file.items, "__hmd_kernel").expect("inner kernel");
    let mut v = Vec::new();
    violations(inner.block.to_token_stream(), true, &mut v);
    assert!(v.is_empty(), "kernel body: {v:?}");
    let mut v = Vec::new();
    violations(tokens, false, &mut v);
    assert!(v.is_empty(), "expansion: {v:?}");
}

#[test]
fn errors_are_collected_not_thrown() {
    let tokens = crate::expand::kernel(
        quote!(order = 2),
        quote!(
            fn f(v: DualVector, s: Hmd) -> Hmd {
                let a = v + s;
                let b = sinh(s);
                if true {
                    s
                } else {
                    s
                }
            }
        ),
    );
    let text = tokens.to_string();
    assert_eq!(text.matches("compile_error").count(), 3, "{text}");
    assert!(text.contains("DualVector + Hmd"));
    assert!(text.contains("unknown kernel function `sinh`"));
    assert!(text.contains("`if` is not allowed"));
}

/// The interpreter over `f64` computes the runtime's expression.
#[test]
fn interpreter_over_f64_matches_runtime() {
    let block: syn::Block = syn::parse2(quote!({
        let n = norm(v);
        let (s, c) = sin_cos(n);
        (v / n * s + v * c, n.powi(3) - 2.0)
    }))
    .unwrap();
    let h = |x: f64| Hmd::<f64, 3>::from_coefficients([x, 0.5, -0.25], [0.1, 0.0, 0.2]);
    let v = DualVector([h(1.0), h(-2.0), h(0.5)]);
    let mut errors = Errors::default();
    let mut interp = Interp::<f64, 3>::new(&mut errors);
    interp.bind("v".into(), Value::Vector(v));
    let result = interp.block(&block);
    assert!(errors.is_empty());
    let Value::Tuple(items) = result else {
        panic!("a tuple")
    };
    let n = v.dot(&v).sqrt();
    let (s, c) = n.sin_cos();
    let want = v.scale(&n.recip()).scale(&s).add(&v.scale(&c));
    let Value::Vector(got) = &items[0] else {
        panic!("a vector")
    };
    assert_eq!(got, &want);
    let Value::Hmd(p) = &items[1] else {
        panic!("an Hmd")
    };
    assert_eq!(*p, n.powi(3) - Hmd::constant(2.0));
}

#[test]
fn opw_expansion_is_straight_line_and_checks_its_arguments() {
    for attr in [
        quote!(
            order = 2,
            a1 = 0.025,
            a2 = -0.035,
            b = 0.0,
            c1 = 0.400,
            c2 = 0.315,
            c3 = 0.365,
            c4 = 0.080,
            offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0],
            sign_corrections = [-1, 1, 1, -1, 1, -1],
        ),
        quote!(order = 2, params = runtime),
    ] {
        let tokens = crate::opw::opw(
            attr,
            quote!(
                pub struct Kr6;
            ),
        );
        let file: syn::File = syn::parse2(tokens.clone()).expect("expansion parses");
        for name in ["__ik_flat_body", "__fk_flat_body", "__ik_error_flat_body"] {
            let f = find_fn(&file.items, name).expect("kernel present");
            let mut v = Vec::new();
            violations(f.block.to_token_stream(), true, &mut v);
            assert!(v.is_empty(), "{name}: {v:?}");
        }
        check_dispatchers(&file, &["ik_flat", "fk_flat", "ik_error_flat"]);
        let mut v = Vec::new();
        violations(without_batches_of(&file, 3), false, &mut v);
        assert!(v.is_empty(), "expansion: {v:?}");
        let text = tokens.to_string();
        assert!(
            text.contains("joints : & mut [f64 ; 144] , status : & mut [u32 ; 8]"),
            "{text}"
        );
    }
    // Several mistakes at once, each its own error.
    let tokens = crate::opw::opw(
        quote!(
            order = 12,
            a1 = x,
            c2 = -1.0,
            sign_corrections = [1, 1],
            wrist = 3
        ),
        quote!(
            struct Bad;
        ),
    );
    let text = tokens.to_string();
    for want in [
        "order 12 is outside",
        "`a1` must be a number literal",
        "`sign_corrections` needs 6 values",
        "unknown key `wrist`",
        "missing `a2 = ...`",
    ] {
        assert!(text.contains(want), "{want}: {text}");
    }
    assert!(!text.contains("fn ik_flat"), "no kernels on errors");
}
