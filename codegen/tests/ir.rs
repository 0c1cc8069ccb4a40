//! IR unit tests in text form (folding, identities, CSE, DCE), determinism, and that the
//! constant axes of the paper's arm vanish from its kernels.

mod common;
use common::*;
use hmd_codegen::ir::{simplify, Graph, Node};
use hmd_codegen::{c_header, ik_kernel, op_counts, rust_source, Axes, KernelSpec};

fn s(t: &str) -> String {
    simplify(t).unwrap()
}

#[test]
fn constant_folding() {
    assert_eq!(s("(+ 1 2)"), "3");
    assert_eq!(s("(* (sqrt 4) y)"), "(* 2 y)");
    assert_eq!(s("(sin 0)"), "0");
    assert_eq!(s("(cos 0)"), "1");
    assert_eq!(s("(atan2 0 -1)"), format!("{:?}", std::f64::consts::PI));
    assert_eq!(s("(< 1 2)"), "1");
    assert_eq!(s("(<= 2 1)"), "0");
    assert_eq!(s("(select 0 x y)"), "y");
    assert_eq!(s("(select (< 1 2) x y)"), "x");
    assert_eq!(s("(max 1 (- 3 5))"), "1");
    assert_eq!(s("(finite (/ 1 0))"), "0");
    assert_eq!(s("(+ x (* 2 (- 3 3)))"), "x");
}

#[test]
fn algebraic_identities() {
    for (input, want) in [
        ("(+ x 0)", "x"),
        ("(+ 0 x)", "x"),
        ("(- x 0)", "x"),
        ("(- 0 x)", "(neg x)"),
        ("(* x 0)", "0"),
        ("(* 1 x)", "x"),
        ("(* x -1)", "(neg x)"),
        ("(/ x 1)", "x"),
        ("(neg (neg x))", "x"),
        ("(+ x (neg y))", "(- x y)"),
        ("(- x (neg y))", "(+ x y)"),
        ("(* (neg x) (neg y))", "(* x y)"),
        ("(select c x x)", "x"),
        ("(< x x)", "0"),
    ] {
        assert_eq!(s(input), want, "{input}");
    }
}

#[test]
fn ieee_unsafe_rewrites_are_not_applied_to_finite() {
    // x - x is NaN for infinite x: neither the subtraction nor finite() may fold.
    assert_eq!(s("(finite (- x x))"), "(finite (- x x))");
    assert_eq!(s("(<= x x)"), "(<= x x)");
    assert_eq!(s("(/ x 3)"), "(/ x 3)");
}

#[test]
fn common_subexpressions_are_shared() {
    let mut g = Graph::new();
    let a = g.parse("(* (+ x y) (+ y x))").unwrap();
    // (+ x y) and (+ y x) are one node (commutative canonical order): x, y, +, *.
    assert_eq!(g.len(), 4);
    let b = g.parse("(* (+ y x) (+ x y))").unwrap();
    assert_eq!(a, b);
    assert_eq!(g.to_sexpr(a), "(* (+ x y) (+ x y))");
    let sched = g.schedule(&[a]);
    assert_eq!(sched.len(), 4);
}

#[test]
fn dead_code_is_eliminated() {
    let mut g = Graph::new();
    let dead = g.parse("(sqrt (* x z))").unwrap();
    let live = g.parse("(+ x y)").unwrap();
    let sched = g.schedule(&[live]);
    assert!(!sched.contains(&dead));
    assert_eq!(sched.len(), 3, "x, y and the addition");
    assert_eq!(g.counts(&[live]).total(), 1);
    assert_eq!(g.counts(&[live, dead]).total(), 3);
    // The schedule is in arena order: operands first.
    for w in sched.windows(2) {
        assert!(w[0] < w[1]);
    }
    for &id in &sched {
        for a in g.node(id).args() {
            assert!(a < id);
        }
    }
}

#[test]
fn constant_axes_vanish_from_the_kernel() {
    let k = ik_kernel(&spec(3, Axes::Constant(paper_lines()))).unwrap();
    for id in k.schedule() {
        let node = k.graph().node(id);
        let trivial = |x: f64| x == 0.0 || x == 1.0 || x == -1.0;
        let has = |i| k.graph().constant_value(i).is_some_and(trivial);
        match node {
            Node::Mul(a, b) => assert!(!has(a) && !has(b), "{}", k.graph().to_sexpr(id)),
            Node::Div(_, b) => assert!(!has(b), "{}", k.graph().to_sexpr(id)),
            Node::Add(a, b) | Node::Sub(a, b) => {
                let zero = |i| k.graph().constant_value(i) == Some(0.0);
                assert!(!zero(a) && !zero(b), "{}", k.graph().to_sexpr(id))
            }
            _ => {}
        }
        assert!(!matches!(node, Node::Input(n) if k.graph().inputs()[n as usize].array == "axes"));
    }
    // Folding the axes removes more than a third of the traced operations (the traced
    // code already factors the chain constants out of the branches, Eq. 32-37).
    let c = op_counts(&spec(3, Axes::Constant(paper_lines()))).unwrap();
    assert!(c.ik_after.total() * 3 < c.ik_before.total() * 2, "{:?}", c);
    let r = op_counts(&spec(3, Axes::Runtime)).unwrap();
    assert!(c.ik_after.total() < r.ik_after.total());
}

#[test]
fn output_is_deterministic() {
    let sp = spec(2, Axes::Constant(paper_lines()));
    let a = c_header(&sp, "p").unwrap();
    // A fresh thread has fresh hash-map seeds: the output must not depend on them.
    let b = std::thread::spawn({
        let sp = sp.clone();
        move || c_header(&sp, "p").unwrap()
    })
    .join()
    .unwrap();
    assert_eq!(a, b);
    let r1 = rust_source(&sp).unwrap();
    let r2 = std::thread::spawn(move || rust_source(&sp).unwrap())
        .join()
        .unwrap();
    assert_eq!(r1, r2);
}

#[test]
fn errors_say_what_is_wrong() {
    let e = c_header(&spec(11, Axes::Runtime), "p")
        .unwrap_err()
        .to_string();
    assert!(e.contains("order 11") && e.contains("0 to 10"), "{e}");
    let l = paper_lines();
    let parallel = KernelSpec {
        name: "bad".into(),
        order: 1,
        axes: Axes::Constant([l[0], l[0], l[2]]),
        scalar: hmd_codegen::ScalarType::F64,
    };
    let e = c_header(&parallel, "p").unwrap_err().to_string();
    assert!(e.contains("parallel") && e.contains("bad"), "{e}");
    let e = c_header(&spec(1, Axes::Runtime), "9p")
        .unwrap_err()
        .to_string();
    assert!(e.contains("prefix"), "{e}");
    let e = c_header(&spec(1, Axes::Runtime), "int")
        .unwrap_err()
        .to_string();
    assert!(e.contains("keyword"), "{e}");
}

/// Compares `text` with the committed file, or rewrites it with HMD_BLESS=1.
fn snapshot(path: &str, text: &str) {
    let full = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    if std::env::var_os("HMD_BLESS").is_some() {
        std::fs::write(&full, text).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&full).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run with HMD_BLESS=1 to create it)",
            full.display()
        )
    });
    assert!(
        want == text,
        "{} differs from the generated text (rerun with HMD_BLESS=1 if the change is intended)",
        full.display()
    );
}

#[test]
fn snapshot_paper_arm_order_3_header() {
    let h = c_header(&spec(3, Axes::Constant(paper_lines())), "paper_arm").unwrap();
    // No Rust format placeholder left unfilled in the text (`{up}_NO_LANES` once was).
    for (i, line) in h.lines().enumerate() {
        let b = line.as_bytes();
        for (at, _) in line.match_indices('{') {
            let name: Vec<u8> = b[at + 1..]
                .iter()
                .copied()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == b'_')
                .collect();
            assert!(
                name.is_empty() || b.get(at + 1 + name.len()) != Some(&b'}'),
                "line {}: unfilled placeholder: {line}",
                i + 1
            );
        }
    }
    snapshot("tests/snapshots/paper_arm_order3.h", &h);
}

#[test]
fn op_count_table_orders_0_to_8() {
    let table = hmd_codegen::op_count_table("paper_arm", paper_lines(), 0..=8).unwrap();
    // The OPW kernels of the KUKA KR6 R700 sixx (8 branches of 6 joints; b = 0 folds).
    let opw = hmd_codegen::op_count_table_for("kuka_kr6_r700_sixx", Axes::Opw(kuka_opw()), 0..=4)
        .unwrap();
    let text = format!(
        "<!-- generated by `HMD_BLESS=1 cargo test -p hmd-codegen --test ir`, do not edit -->\n\n\
         ## 3C chain: the paper's arm\n\n{table}\n\
         ## OPW arm: KUKA KR6 R700 sixx (8 branches x 6 joints)\n\n{opw}"
    );
    snapshot("OPCOUNTS.md", &text);
    readme_op_counts(&table);
}

/// README.md's operation-count table (under "**Operation counts**") is the paper arm's
/// table, row for row; HMD_BLESS=1 rewrites it there.
fn readme_op_counts(table: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../README.md");
    let readme = std::fs::read_to_string(&path).unwrap();
    let want: Vec<&str> = table.lines().filter(|l| l.starts_with('|')).collect();
    let lines: Vec<&str> = readme.lines().collect();
    let intro = lines
        .iter()
        .position(|l| l.starts_with("**Operation counts**"))
        .expect("README.md has an **Operation counts** paragraph");
    let start = intro
        + lines[intro..]
            .iter()
            .position(|l| l.starts_with("| order |"))
            .expect("README.md: the operation-count table after its paragraph");
    let len = lines[start..]
        .iter()
        .take_while(|l| l.starts_with('|'))
        .count();
    if std::env::var_os("HMD_BLESS").is_some() {
        let mut out: Vec<&str> = lines[..start].to_vec();
        out.extend(&want);
        out.extend(&lines[start + len..]);
        let mut text = out.join("\n");
        text.push('\n');
        std::fs::write(&path, text).unwrap();
        return;
    }
    assert!(
        lines[start..start + len] == want[..],
        "README.md's operation-count table (line {}) differs from codegen/OPCOUNTS.md's paper \
         arm table (rerun with HMD_BLESS=1 if the change is intended)",
        start + 1
    );
}

#[test]
fn negative_constants_fold_into_the_operation() {
    assert_eq!(s("(+ x -2)"), "(- x 2)");
    assert_eq!(s("(+ -2 x)"), "(- x 2)");
    assert_eq!(s("(- x -2)"), "(+ x 2)");
    assert_eq!(s("(- (neg x) y)"), "(neg (+ x y))");
    assert_eq!(s("(/ x (neg y))"), "(neg (/ x y))");
}
