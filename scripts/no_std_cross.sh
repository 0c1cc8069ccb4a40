#!/usr/bin/env bash
# Cross-builds hmd-runtime without std (and the #![no_std] check crate with its panic
# handler) for bare-metal targets whose standard library rustup cannot download here.
#
# It uses Debian bookworm's rustc-web 1.85 (the workspace's rust-version), fetched with
# `apt-get download` and unpacked with `dpkg -x` into $HMD_CROSS_DIR (nothing is installed
# on the system), and builds `core` for each target from that release's rust-web-src with
# cargo's `-Zbuild-std=core`, an unstable flag that stable cargo accepts under
# RUSTC_BOOTSTRAP=1. No linker is needed: libraries (rlibs) only.
#
# Exit status: 0 built, 3 the toolchain could not be fetched (no apt-get, no rustc-web 1.85
# in the archive, a download failed: nothing was checked), anything else a failed build.
#
# Usage: scripts/no_std_cross.sh [TARGET...]
#   default targets: thumbv7em-none-eabihf (Cortex-M4F/M7), thumbv8m.main-none-eabihf
#   (Cortex-M33), riscv32imac-unknown-none-elf.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
dir=${HMD_CROSS_DIR:-/tmp/hmd-no-std-cross}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(thumbv7em-none-eabihf thumbv8m.main-none-eabihf riscv32imac-unknown-none-elf)

if [ ! -x "$dir/root/usr/bin/cargo" ]; then
  command -v apt-get >/dev/null || { echo "needs apt-get (Debian bookworm)" >&2; exit 3; }
  ver=$(apt-cache policy rustc-web | grep -oE '1\.85\.[^ ]+' | head -1 || true)
  if [ -z "$ver" ]; then
    apt-get update -qq || true
    ver=$(apt-cache policy rustc-web | grep -oE '1\.85\.[^ ]+' | head -1 || true)
  fi
  [ -n "$ver" ] || { echo "no rustc-web 1.85 in the apt lists" >&2; exit 3; }
  mkdir -p "$dir/dl" "$dir/root"
  if ! (
    cd "$dir/dl"
    apt-get download -q "rustc-web=$ver" "cargo-web=$ver" "libstd-rust-web-1.85=$ver" \
      "libstd-rust-web-dev=$ver" "rust-web-src=$ver" libllvm19 libpcre3 libhttp-parser2.9 &&
      for f in *.deb; do dpkg -x "$f" "$dir/root" || exit 1; done
  ); then
    echo "could not fetch Debian's rustc-web 1.85" >&2
    rm -rf "$dir/root"
    exit 3
  fi
fi

D=$dir/root/usr
export LD_LIBRARY_PATH=$D/lib/x86_64-linux-gnu:$dir/root/lib/x86_64-linux-gnu
export RUSTC=$D/bin/rustc RUSTDOC=$D/bin/rustdoc RUSTC_BOOTSTRAP=1
export CARGO_TARGET_DIR=$dir/target
cargo=$D/bin/cargo
cd "$repo"
"$cargo" -V || exit 3
"$RUSTC" -V || exit 3
for t in "${targets[@]}"; do
  echo "== $t"
  "$cargo" build --locked -p hmd-runtime --no-default-features --target "$t" -Zbuild-std=core
  "$cargo" build --locked -p hmd-no-std-check --features panic-handler --release --target "$t" -Zbuild-std=core
done
echo "== built for: ${targets[*]}"
