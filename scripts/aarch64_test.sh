#!/usr/bin/env bash
# Builds and runs codegen-build-test's suites for aarch64 Linux: the Rust kernels that
# hmd-codegen emits at build time (orders 0-6, constant and runtime axes, single calls and
# batches; on aarch64 the Rust batch is the loop over the single call) and the C headers
# compiled for aarch64 (NEON lanes) and called through FFI, each against hmd-runtime
# computed on aarch64, under user-mode emulation (qemu-aarch64). Not part of CI: it takes
# about 10 minutes on a 2-core machine (std built from source, then the suites emulated).
#
# rustup cannot download the aarch64 standard library on this project's machines, so the
# toolchain is Debian's rustc-web 1.85 (scripts/rustc_web.sh) and std is built from its
# source with `-Zbuild-std` (RUSTC_BOOTSTRAP=1). Linker and C compiler:
# aarch64-linux-gnu-gcc (Debian gcc-aarch64-linux-gnu); emulator: qemu-aarch64 (qemu-user).
# The root package's suites need rustc 1.89 (num-dual, rs-opw-kinematics) and are not
# built this way; the macros expand through the same emitter as the Rust checked here.
#
# Exit status: 0 passed, 3 a tool is missing or the toolchain could not be fetched
# (nothing was checked), anything else a failed build or test.
#
# Usage: scripts/aarch64_test.sh [TEST FILTER...]
set -euo pipefail
cd "$(dirname "$0")/.."
for tool in aarch64-linux-gnu-gcc qemu-aarch64; do
  command -v "$tool" >/dev/null || {
    echo "$tool not found (apt-get install gcc-aarch64-linux-gnu qemu-user)" >&2
    exit 3
  }
done
. scripts/rustc_web.sh
export CARGO_TARGET_DIR=$dir/target-aarch64
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L /usr/aarch64-linux-gnu"
export CC_aarch64_unknown_linux_gnu=aarch64-linux-gnu-gcc
"$cargo" test --locked -p codegen-build-test --target aarch64-unknown-linux-gnu \
  -Zbuild-std=std,panic_unwind -- "$@"
echo "== codegen-build-test passed on aarch64-unknown-linux-gnu (qemu-aarch64)"
