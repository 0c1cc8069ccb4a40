# Sourced by scripts/no_std_cross.sh and scripts/aarch64_test.sh: fetches Debian bookworm's
# rustc-web 1.85 (the workspace's rust-version; rustup cannot download other targets'
# standard libraries on this project's machines) with `apt-get download` and unpacks it
# with `dpkg -x` into $HMD_CROSS_DIR (default /tmp/hmd-no-std-cross; nothing is installed
# on the system), then exports RUSTC, RUSTDOC, RUSTC_BOOTSTRAP=1 (so that stable cargo
# accepts -Zbuild-std) and sets $cargo. Exits 3 when the toolchain cannot be fetched.
dir=${HMD_CROSS_DIR:-/tmp/hmd-no-std-cross}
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
cargo=$D/bin/cargo
"$cargo" -V || exit 3
"$RUSTC" -V || exit 3
