//! The C header on aarch64: compiled by a cross compiler (`aarch64-linux-gnu-gcc`, Debian
//! package gcc-aarch64-linux-gnu; `.ci/run` installs it when it can) as C99 with
//! `-Wall -Wextra -Wpedantic -Werror`, the batch on 2 NEON lanes. Compiled here; `c_batch.rs`
//! (`neon_batch_runs_on_aarch64_and_agrees_with_x86_64`) also runs it, under user-mode
//! emulation. Also an OPW arm's header with `ik_tracked` (the running error bound, order
//! 1), compiled. Without the cross compiler the test says so and checks nothing.

mod common;
use common::*;
use hmd_codegen::{c_header_with, Axes, EmitOptions};
use hmd_runtime::OpwArm;
use std::process::Command;

#[test]
fn header_compiles_for_aarch64_with_neon_lanes() {
    let cc = "aarch64-linux-gnu-gcc";
    if Command::new(cc).arg("--version").output().is_err() {
        eprintln!("{cc} not installed: the aarch64 build is not checked");
        return;
    }
    let dir = std::env::temp_dir().join(format!("hmd-cross-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let kr6 = Axes::Opw(OpwArm::from_flat_unchecked(&hmd_test_kit::opw_params::KR6));
    let tracked = EmitOptions {
        tracked: true,
        ..EmitOptions::default()
    };
    for (tag, axes, order, options, entry) in [
        (
            "c",
            Axes::Constant(paper_lines()),
            2,
            EmitOptions::default(),
            "k_ik_many",
        ),
        ("r", Axes::Runtime, 2, EmitOptions::default(), "k_ik_many"),
        ("opw-tracked", kr6, 1, tracked, "k_ik_tracked_many"),
    ] {
        let header = c_header_with(&spec(order, axes), "k", &options).unwrap();
        std::fs::write(dir.join("k.h"), header).unwrap();
        let src = dir.join(format!("{tag}.c"));
        std::fs::write(&src, "#define K_IMPLEMENTATION\n#include \"k.h\"\n").unwrap();
        let obj = dir.join(format!("{tag}.o"));
        let out = Command::new(cc)
            .args(common::STRICT_C99)
            .args(["-c", "-I"])
            .arg(&dir)
            .arg(&src)
            .arg("-o")
            .arg(&obj)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{tag}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let dis = Command::new("aarch64-linux-gnu-objdump")
            .arg("-d")
            .arg(&obj)
            .output()
            .unwrap();
        let asm = String::from_utf8_lossy(&dis.stdout);
        // The batch's lanes are NEON vectors of two doubles.
        let neon = asm
            .lines()
            .filter(|l| l.contains("fmul\tv") && l.contains(".2d"))
            .count();
        assert!(
            asm.contains(&format!("<{entry}>:")) && neon > 100,
            "{tag}: {neon} NEON multiplies"
        );
        eprintln!("aarch64 {tag}: compiled, {neon} two-lane NEON multiplies");
    }
    std::fs::remove_dir_all(&dir).ok();
}
