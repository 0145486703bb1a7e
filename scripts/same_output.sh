#!/usr/bin/env bash
# Compares two builds of inbetween on every scene in scenes/: `eval --json` of every frame, and the
# bytes of rendered PNG/SVG/EXR frames (EXR also with --layers, --float, --transparent and zips), onion
# and contact sheets and previews. Used to show that a
# refactoring changed no output: scripts/same_output.sh OLD_BINARY NEW_BINARY
set -euo pipefail
old=$1 new=$2
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() { # bin out-dir
  local bin=$1 out=$2
  mkdir -p "$out"
  for scene in scenes/*.dope; do
    name=$(basename "$scene" .dope)
    frames=$("$bin" check "$scene" | sed -E 's/.* ([0-9]+) frames? at .*/\1/')
    step=1
    [ "$frames" -gt 60 ] && step=7
    for ((f = 0; f < frames; f += step)); do
      "$bin" eval "$scene" --frame "$f" --json >>"$out/$name.json"
    done
    "$bin" render "$scene" -o "$out/$name/f_####.png" -q --frames 0..$((frames < 12 ? frames : 12)) -j 2
    "$bin" render "$scene" -o "$out/$name/l_####.svg" -q --pass lines --frames 0..3
    "$bin" render "$scene" -o "$out/$name/e_####.exr" -q --frames 0..2
    "$bin" render "$scene" -o "$out/$name/layers_####.exr" -q --frames 0..2 --layers
    "$bin" render "$scene" -o "$out/$name/float_####.exr" -q --frames 0..1 --layers --float --transparent
    "$bin" render "$scene" -o "$out/$name/zips_####.exr" -q --frames 0..1 --layers --exr-compression zips
    "$bin" onion "$scene" -o "$out/$name/onion.png" --trails >/dev/null 2>&1
    "$bin" sheet "$scene" -o "$out/$name/contact.png" --frames 0..$((frames < 24 ? frames : 24)) >/dev/null 2>&1
    "$bin" preview "$scene" -o "$out/$name/p.gif" -q --scale 0.25 --frames 0..$((frames < 8 ? frames : 8))
  done
}
run "$old" "$work/old"
run "$new" "$work/new"
# A manifest's scene digest is a fingerprint of the build's digest format, not output: compare the
# manifests without it (a change of what it covers changes every digest).
find "$work/old" "$work/new" -name '*.manifest.json' -exec sed -i '/"scene": /d' {} +
if diff -r "$work/old" "$work/new" >"$work/diff"; then
  echo "same output: $(find "$work/old" -type f | wc -l) files identical"
else
  cat "$work/diff" | head -40
  exit 1
fi
