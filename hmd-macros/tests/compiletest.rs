//! Compile-fail UI suite of the macros: one mistake per file in tests/ui/ (plus
//! several_errors.rs), each with the expected compiler output in a `.stderr` file.
//! Regenerate with `TRYBUILD=overwrite cargo test -p hmd-macros --test compiletest` and review.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
