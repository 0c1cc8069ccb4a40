#!/usr/bin/env bash
# Stack frame and code size of every emitted C kernel, orders 0-10, double and float,
# at -O2 and -Os (gcc -fstack-usage; sizes from nm -S and size(1)).
#
# usage: scripts/stack_usage/run.sh [ROBOT.toml] [--runtime-axes]  > table.md
#   env: HMD (default target/release/hmd; built if missing), CC (gcc), JOBS (2),
#        ORDERS (default "0 1 2 3 4 5 6 7 8 9 10"), CFLAGS_EXTRA (e.g. -mcpu=cortex-m4
#        -mfloat-abi=hard -mfpu=fpv4-sp-d16 with CC=arm-none-eabi-gcc).
# Prints a markdown table: per order, scalar and optimization level, the frame of each
# kernel (bytes, and gcc's qualifier: static = fixed size) and the object's text size.
set -euo pipefail
cd "$(dirname "$0")/../.."
robot=${1:-examples/paper_arm.toml}
axes_flag=${2:-}
HMD=${HMD:-target/release/hmd}
CC=${CC:-gcc}
JOBS=${JOBS:-2}
ORDERS=${ORDERS:-"0 1 2 3 4 5 6 7 8 9 10"}
CFLAGS_EXTRA=${CFLAGS_EXTRA:-}
[ -x "$HMD" ] || cargo build --release -p hmd --bin hmd >&2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

jobs_list=()
for order in $ORDERS; do
  for scalar in double float; do
    d="$tmp/$order-$scalar"
    mkdir -p "$d"
    # shellcheck disable=SC2086
    "$HMD" emit-c --robot "$robot" --order "$order" --scalar "$scalar" --prefix k $axes_flag \
      --out "$d/k.h" 2>/dev/null
    printf '#define K_IMPLEMENTATION\n#include "k.h"\n' > "$d/k.c"
    for opt in O2 Os; do
      jobs_list+=("$d $opt")
    done
  done
done

compile() {
  local d=$1 opt=$2
  # shellcheck disable=SC2086
  (cd "$d" && $CC -std=c99 -"$opt" -fstack-usage $CFLAGS_EXTRA -c k.c -o "k-$opt.o") 2>"$d/err-$opt.txt" || { cat "$d/err-$opt.txt" >&2; exit 1; }
}
export -f compile
export CC CFLAGS_EXTRA
printf '%s\n' "${jobs_list[@]}" | xargs -P "$JOBS" -L 1 bash -c 'compile $0 $1'

frame() { # frame SU FUNC -> "bytes (qualifier)"
  awk -v f="$2" -F'\t' '{ n = split($1, a, ":"); if (a[n] == f) print $2 " " $3 }' "$1"
}
fsize() { # fsize OBJ FUNC -> code bytes
  local hex
  hex=$(nm -S --defined-only "$1" | awk -v f="$2" '$4 == f { print $2 }')
  echo $((16#${hex:-0}))
}
kinds="ik fk ik_error"
[ "$axes_flag" = "--runtime-axes" ] && kinds="$kinds check_axes"
echo "| order | scalar | opt | ik frame | fk frame | ik_error frame | ik code | fk code | ik_error code | object text |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for order in $ORDERS; do
  for scalar in double float; do
    for opt in O2 Os; do
      d="$tmp/$order-$scalar"
      row="| $order | $scalar | -$opt"
      for f in ik fk ik_error; do
        row="$row | $(frame "$d/k-$opt.su" "k_$f" | awk '{print $1}')"
      done
      for f in ik fk ik_error; do
        row="$row | $(fsize "$d/k-$opt.o" "k_$f")"
      done
      text=$(size "$d/k-$opt.o" | awk 'NR == 2 { print $1 }')
      quals=$(cat "$d/k-$opt.su" | awk -F'\t' '{print $3}' | sort -u | tr '\n' ' ')
      echo "$row | $text |"
      [ "$quals" = "static " ] || echo "<!-- order $order $scalar -$opt: qualifiers $quals -->"
    done
  done
done
echo
echo "Frames and sizes in bytes; $($CC --version | head -1); $CC -std=c99 -fstack-usage $CFLAGS_EXTRA; robot $robot ${axes_flag:-(constant axes)}."
