//! Sets `cfg(hmd_lanes)` when the compiler is Rust 1.89 or later: the SIMD lanes of
//! `hmd_runtime::lanes` (x86-64) need safe `#[target_feature]` functions (1.86), safe
//! calls of the `core::arch` intrinsics inside them (1.87) and the AVX-512 intrinsics
//! (1.89). With an older compiler the crate builds without that module (the rest needs
//! 1.85), and kernels emitted with lanes do not build (emit them with lanes off).

use std::process::Command;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(hmd_lanes)");
    println!("cargo::rerun-if-changed=build.rs");
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let minor = Command::new(rustc)
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|v| {
            // "rustc 1.95.0 (hash date)"
            let mut parts = v.split_whitespace().nth(1)?.split('.');
            let major: u32 = parts.next()?.parse().ok()?;
            let minor: u32 = parts.next()?.parse().ok()?;
            (major == 1).then_some(minor)
        });
    if minor.is_some_and(|m| m >= 89) {
        println!("cargo::rustc-cfg=hmd_lanes");
    }
}
