#!/usr/bin/env bash
# Bytes must not depend on the CPU: renders PNG and EXR frames natively and under qemu-x86_64 user-mode
# emulation of CPUs without AVX2 (Nehalem: SSE4.2) and with it (Haswell), and checks that every file
# has the same SHA-256. vello's SIMD level is pinned; zlib-rs (EXR's deflate) and simd-adler32 pick
# AVX2 code at run time, which must not change a byte. Installs Debian's qemu-user when missing.
# Run as root: scripts/cpu_test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${INBETWEEN:-$PWD/target/release/inbetween}
[ -x "$bin" ] || cargo build --release --locked
if ! command -v qemu-x86_64 >/dev/null; then
  echo "cpu_test: installing qemu-user"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-user >/dev/null
fi
work=$(mktemp -d /tmp/inbetween-cpu.XXXXXX)
trap 'rm -rf "$work"' EXIT
started=$(date +%s)
render() { # runner... -- folder
  local out=$1
  shift
  mkdir -p "$work/$out"
  # Frame 0 is where a fused multiply-add at the AVX2 level once moved two pixels (vendor/fearless_simd).
  "$@" render scenes/reference.dope -q --frames 0,72 -o "$work/$out/ref_####.png"
  "$@" render scenes/reference.dope -q --frames 72 -o "$work/$out/ref_####.exr"
  "$@" render scenes/two_cels.dope -q --frames 9 -o "$work/$out/layers_##.exr" --layers
  "$@" render scenes/two_cels.dope -q --frames 9 -o "$work/$out/float_##.exr" --float
  "$@" render scenes/two_cels.dope -q --frames 9 -o "$work/$out/cel_##.png" --cels card --transparent
}
render native "$bin"
for cpu in Nehalem Haswell; do
  render "$cpu" qemu-x86_64 -cpu "$cpu" "$bin" 2>/dev/null
done
status=0
for f in "$work"/native/*; do
  name=$(basename "$f")
  for cpu in Nehalem Haswell; do
    if ! cmp -s "$f" "$work/$cpu/$name"; then
      echo "cpu_test: $name differs under -cpu $cpu" >&2
      status=1
    fi
  done
done
count=$(ls "$work/native" | wc -l)
[ "$status" = 0 ] && echo "cpu_test: $count files byte-identical natively and under qemu -cpu Nehalem and Haswell ($(($(date +%s) - started)) s)"
exit "$status"
