#!/usr/bin/env bash
# Compositors read EXR with the OpenEXR library, not the exr crate: renders EXR frames with every
# compression inbetween writes itself (zip, the default, whose half-float blocks are deflated from runs
# by src/export/zlib_runs.rs; zips; none) and with the exr crate's piz, --layers, --float and a
# transparent cel, reads each with OpenEXR's own Python bindings (pip OpenEXR, the C++ library), and
# checks that every channel of every file holds exactly the samples of the uncompressed render.
# Installs OpenEXR and numpy with pip when missing. Run: scripts/openexr_test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${INBETWEEN:-$PWD/target/release/inbetween}
[ -x "$bin" ] || cargo build --release --locked
if ! python3 -c "import OpenEXR, numpy" 2>/dev/null; then
  echo "openexr_test: installing OpenEXR and numpy"
  python3 -m pip install -q --root-user-action=ignore "OpenEXR==3.5.3" "numpy>=2,<3"
fi
work=$(mktemp -d /tmp/inbetween-openexr.XXXXXX)
trap 'rm -rf "$work"' EXIT
started=$(date +%s)
# case: scene, frames, options
cases=(
  "reference scenes/reference.dope 0,72,200"
  "layers scenes/reference.dope 72 --layers"
  "float scenes/two_cels.dope 9 --float"
  "cel scenes/two_cels.dope 9 --cels card --transparent"
)
for case in "${cases[@]}"; do
  read -r name scene frames options <<<"$case"
  # shellcheck disable=SC2086
  for compression in none zip zips piz; do
    mkdir -p "$work/$compression"
    "$bin" render "$scene" -q --frames "$frames" -o "$work/$compression/${name}_####.exr" \
      --exr-compression "$compression" $options
  done
done
python3 - "$work" <<'PY'
import pathlib, sys
import numpy as np
import OpenEXR

work = pathlib.Path(sys.argv[1])
names = {
    "none": "NO_COMPRESSION",
    "zip": "ZIP_COMPRESSION",
    "zips": "ZIPS_COMPRESSION",
    "piz": "PIZ_COMPRESSION",
}


def read(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        compression = str(f.header()["compression"])
        return compression, {k: np.array(c.pixels) for k, c in f.channels().items()}


files = sorted((work / "none").glob("*.exr"))
assert files, "nothing rendered"
checked = 0
for reference in files:
    _, want = read(reference)
    for compression in ("zip", "zips", "piz"):
        path = work / compression / reference.name
        told, got = read(path)
        assert names[compression] in told, f"{path}: OpenEXR reads {told}"
        assert sorted(got) == sorted(want), f"{path}: channels {sorted(got)} against {sorted(want)}"
        for channel, samples in want.items():
            if not np.array_equal(got[channel], samples):
                differ = int(np.count_nonzero(got[channel] != samples))
                sys.exit(f"openexr_test: {path} {channel}: {differ} samples differ from the uncompressed render")
        checked += len(want)
print(f"openexr_test: {len(files)} frames x 3 compressions, {checked} channels read by OpenEXR "
      f"{OpenEXR.__version__}, every sample equal to the uncompressed render", end="")
PY
echo " ($(($(date +%s) - started)) s)"
