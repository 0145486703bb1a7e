#!/usr/bin/env bash
# Makes scenes/sound/line.wav, the line of dialogue scenes/lipsync.dope lip-syncs (Debian's espeak-ng:
# `apt-get install espeak-ng sox`), 16-bit mono at 22050 Hz, about 60 KB. The phoneme file beside it,
# scenes/sound/line.dat, was timed by hand against this sound at 24 fps (Papagayo's MohoSwitch1 format).
set -euo pipefail
cd "$(dirname "$0")/../scenes/sound"
espeak-ng -v en-us -s 130 -w line.wav "Hello, how are you?"
soxi line.wav
