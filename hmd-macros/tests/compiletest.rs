//! Compile-fail UI suite of the macros: one mistake per file in tests/ui/ (plus
//! several_errors.rs), each with the expected compiler output in a `.stderr` file.
//! Regenerate with `TRYBUILD=overwrite cargo test -p hmd-macros --test compiletest` and review.

#[test]
fn ui() {
    // CI (.ci/run) builds the workspace with clippy-driver as the workspace's compiler
    // wrapper, and the cargo that trybuild runs would inherit it: the UI cases compile as a
    // user's crate compiles, with rustc alone, wherever the suite runs. (The only test in
    // this binary: nothing reads the environment beside it.)
    for var in ["RUSTC_WORKSPACE_WRAPPER", "CLIPPY_ARGS"] {
        std::env::remove_var(var);
    }
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
