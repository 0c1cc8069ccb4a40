#!/usr/bin/env bash
# Cross-builds hmd-runtime without std (and the #![no_std] check crate and the f32
# firmware example, examples/embedded-f32, with their panic handlers) for bare-metal targets whose standard library rustup cannot download here.
#
# It uses Debian bookworm's rustc-web 1.85 (the workspace's rust-version), fetched by
# scripts/rustc_web.sh into $HMD_CROSS_DIR (nothing is installed on the system), and
# builds `core` for each target from that release's rust-web-src with cargo's
# `-Zbuild-std=core`, an unstable flag that stable cargo accepts under RUSTC_BOOTSTRAP=1.
# No linker is needed: libraries (rlibs) only.
#
# Exit status: 0 built, 3 the toolchain could not be fetched (no apt-get, no rustc-web 1.85
# in the archive, a download failed: nothing was checked), anything else a failed build.
#
# Usage: scripts/no_std_cross.sh [TARGET...]
#   default targets: thumbv7em-none-eabihf (Cortex-M4F/M7), thumbv8m.main-none-eabihf
#   (Cortex-M33), riscv32imac-unknown-none-elf, aarch64-unknown-none (64-bit Arm, bare
#   metal; scripts/aarch64_test.sh runs the kernels on aarch64 Linux under emulation).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(thumbv7em-none-eabihf thumbv8m.main-none-eabihf riscv32imac-unknown-none-elf aarch64-unknown-none)

. scripts/rustc_web.sh
export CARGO_TARGET_DIR=$dir/target
cd "$repo"
for t in "${targets[@]}"; do
  echo "== $t"
  "$cargo" build --locked -p hmd-runtime --no-default-features --target "$t" -Zbuild-std=core
  "$cargo" build --locked -p hmd-no-std-check --features panic-handler --release --target "$t" -Zbuild-std=core
  "$cargo" build --locked -p hmd-embedded-f32 --features panic-handler --release --target "$t" -Zbuild-std=core
done
echo "== built for: ${targets[*]}"
