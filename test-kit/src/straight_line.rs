//! Checks that generated code is straight-line: on Rust tokens ([`token_violations`]) and on
//! `objdump -dr` output ([`disassembly_violations`]).

use proc_macro2::{Delimiter, TokenStream, TokenTree};

/// Calls allowed in a kernel: `f64`/`f32` math, the bit casts of the branch-free select and
/// `black_box`, the optimization barrier on the operands of `max`/`min`/select in the
/// kernels of `hmd_codegen::emit_rust_fn`.
pub const SCALAR_MATH: &[&str] = &[
    "sqrt",
    "sin",
    "cos",
    "atan2",
    "exp",
    "ln",
    "abs",
    "max",
    "min",
    "is_finite",
    "to_bits",
    "from_bits",
    "wrapping_neg",
    "black_box",
];

/// Identifiers that must not appear in a kernel body: control flow, heap types, `unsafe`.
pub const FORBIDDEN: &[&str] = &[
    "if", "match", "loop", "while", "for", "Vec", "Box", "vec", "alloc", "String", "Rc", "Arc",
    "HashMap", "BTreeMap", "unsafe", "return", "break", "continue",
];

/// What [`scan_tokens`] reports besides forbidden identifiers and macro invocations.
#[derive(Clone, Copy, Debug)]
pub struct Scan {
    /// Report calls of anything but [`SCALAR_MATH`] (off for wrapper code that calls the
    /// kernels).
    pub calls: bool,
    /// Report closures (a `|` that does not follow an operand).
    pub closures: bool,
}

/// What a generated single call's run-time dispatcher `name` (`ik_flat` over
/// `__ik_flat_body` and its `#[target_feature]` copies `__ik_flat_v3` and, beside the
/// lanes, `__ik_flat_v4`) may contain beyond straight-line code, as the token scans name
/// it; entry 5, the call of the body, must be present.
pub fn dispatcher_allowed(name: &str) -> [String; 7] {
    [
        "call of `x86_level`".to_string(),
        "`if`".to_string(),
        "`unsafe`".to_string(),
        "`return`".to_string(),
        format!("call of `__{name}_v3`"),
        format!("call of `__{name}_body`"),
        format!("call of `__{name}_v4`"),
    ]
}

/// What in `tokens` is not straight-line code: forbidden identifiers, macro invocations and
/// calls of anything but [`SCALAR_MATH`] (attributes and the parameter list of each
/// `fn NAME(..)` are skipped). Empty when the code is straight-line.
pub fn token_violations(tokens: TokenStream) -> Vec<String> {
    scan_tokens(
        tokens,
        Scan {
            calls: true,
            closures: false,
        },
    )
}

/// [`token_violations`] with a choice of what else to report.
pub fn scan_tokens(tokens: TokenStream, what: Scan) -> Vec<String> {
    let mut out = Vec::new();
    scan(tokens, what, &mut out);
    out
}

fn scan(tokens: TokenStream, what: Scan, violations: &mut Vec<String>) {
    let trees: Vec<TokenTree> = tokens.into_iter().collect();
    let mut i = 0;
    while i < trees.len() {
        match &trees[i] {
            TokenTree::Punct(p) if p.as_char() == '#' => {
                // `#[...]`: an attribute.
                i += 2;
                continue;
            }
            // `name!(...)`, `name![...]`, `name!{...}`: a macro invocation (not the `!` of
            // a bitwise not or of `!=`, which the branch-free select spells).
            TokenTree::Punct(p)
                if p.as_char() == '!'
                    && matches!(trees.get(i.wrapping_sub(1)), Some(TokenTree::Ident(_)))
                    && matches!(trees.get(i + 1), Some(TokenTree::Group(_))) =>
            {
                violations.push(format!("macro invocation near token {i}"));
            }
            // A closure's `|` opens an expression; after an operand it is a bitwise or
            // (the integer status words).
            TokenTree::Punct(p)
                if what.closures
                    && p.as_char() == '|'
                    && !matches!(
                        trees.get(i.wrapping_sub(1)),
                        Some(TokenTree::Group(_) | TokenTree::Literal(_))
                    )
                    && !matches!(trees.get(i.wrapping_sub(1)), Some(TokenTree::Ident(id)) if id != "move") =>
            {
                violations.push(format!("closure near token {i}"));
            }
            TokenTree::Ident(id) => {
                let s = id.to_string();
                if FORBIDDEN.contains(&s.as_str()) {
                    violations.push(format!("`{s}`"));
                }
                if s == "fn" {
                    // `fn name(params)`: a definition, not a call.
                    i += 3;
                    continue;
                }
                if let Some(TokenTree::Group(g)) = trees.get(i + 1) {
                    // `let (t0, t1): (f64, f64);` declares; keywords are not callees.
                    let keyword = matches!(s.as_str(), "let" | "mut" | "as" | "in");
                    if what.calls
                        && g.delimiter() == Delimiter::Parenthesis
                        && !keyword
                        && !SCALAR_MATH.contains(&s.as_str())
                    {
                        violations.push(format!("call of `{s}`"));
                    }
                }
            }
            TokenTree::Group(g) => scan(g.stream(), what, violations),
            _ => {}
        }
        i += 1;
    }
}

/// The result of scanning a disassembly.
#[derive(Clone, Debug, Default)]
pub struct Disassembly {
    /// Instructions seen.
    pub instructions: usize,
    /// Symbols called through the PLT (`R_X86_64_PLT32` relocations).
    pub calls: Vec<String>,
    /// Conditional jumps, loop instructions and allocator references found.
    pub violations: Vec<String>,
}

/// Scans `objdump -dr` output for conditional jumps, loop instructions and references to
/// the allocator, and collects the PLT calls.
pub fn disassembly_violations(asm: &str) -> Disassembly {
    let mut d = Disassembly::default();
    for line in asm.lines() {
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() >= 3 {
            d.instructions += 1;
            let mnemonic = fields[2].split_whitespace().next().unwrap_or("");
            if mnemonic.starts_with('j') && mnemonic != "jmp" {
                d.violations.push(format!("conditional jump: {line}"));
            }
            if mnemonic.starts_with("loop") {
                d.violations.push(format!("loop instruction: {line}"));
            }
        }
        for f in ["malloc", "calloc", "realloc", "free"] {
            if line.contains(&format!("<{f}")) || line.contains(&format!(" {f}-")) {
                d.violations.push(format!("reference to {f}: {line}"));
            }
        }
        if line.contains("R_X86_64_PLT32") {
            if let Some(sym) = line.split_whitespace().last() {
                d.calls
                    .push(sym.split('-').next().unwrap_or(sym).to_string());
            }
        }
    }
    d
}

/// The part of `objdump -d` output that belongs to the functions whose symbol satisfies
/// `keep` (each function's block runs from its `<symbol>:` line to the next blank line):
/// to scan the single-call kernels of an object that also holds batch loops.
pub fn functions(asm: &str, keep: impl Fn(&str) -> bool) -> String {
    let mut out = String::new();
    let mut on = false;
    for line in asm.lines() {
        if let Some(sym) = line
            .trim_end()
            .strip_suffix(">:")
            .and_then(|l| l.split_once(" <"))
            .map(|(_, s)| s)
        {
            on = keep(sym);
        } else if line.trim().is_empty() {
            on = false;
        }
        if on {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_token_scan_catches_branches_loops_heap_and_calls() {
        for (src, what) in [
            (
                "fn f(x: f64) { let t = if x > 0.0 { 1.0 } else { 2.0 }; }",
                "`if`",
            ),
            ("fn f() { for i in 0..3 {} }", "`for`"),
            ("fn f() { let v = Vec::new(); }", "`Vec`"),
            ("fn f(x: f64) { let y = helper(x); }", "call of `helper`"),
            ("fn f() { println!(\"x\"); }", "macro invocation"),
            ("fn f() { let v = vec![1]; }", "macro invocation"),
        ] {
            let v = token_violations(src.parse().unwrap());
            assert!(v.iter().any(|s| s.contains(what)), "{src}: {v:?}");
        }
        let ok = "fn f(x: f64) { let y = f64::sqrt(x) * f64::atan2(x, 1.0); }";
        assert!(token_violations(ok.parse().unwrap()).is_empty());
        // The select's masks: a bitwise not and `!=` are not macro invocations.
        let select = "fn f(c: f64, a: f64, b: f64) { let m = ((c != 0.0) as u64).wrapping_neg(); \
                      let y = f64::from_bits((f64::to_bits(a) & m) | (f64::to_bits(b) & !m)); }";
        let v = token_violations(select.parse().unwrap());
        assert!(!v.iter().any(|s| s.contains("macro")), "{v:?}");
    }

    #[test]
    fn the_disassembly_scan_catches_jumps_and_malloc() {
        let asm = "  10:\t0f 84 00\tje     20 <f+0x20>\n  12:\te8 00\tcall   17 <malloc>\n  17:\tc3\tret\n";
        let d = disassembly_violations(asm);
        assert_eq!(d.instructions, 3);
        assert_eq!(d.violations.len(), 2, "{:?}", d.violations);
        let clean = disassembly_violations("  0:\tc3\tret\n  1:\teb 00\tjmp 3 <g>\n");
        assert!(clean.violations.is_empty());
        let two = format!("0000000000000000 <f>:\n{asm}\n0000000000000020 <g>:\n  20:\tc3\tret\n");
        assert_eq!(
            functions(&two, |s| s == "g"),
            "0000000000000020 <g>:\n  20:\tc3\tret\n"
        );
        assert_eq!(
            disassembly_violations(&functions(&two, |s| s == "f"))
                .violations
                .len(),
            2
        );
    }
}
