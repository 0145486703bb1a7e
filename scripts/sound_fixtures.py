#!/usr/bin/env python3
"""Writes the small sound and lip-sync fixtures of tests/bad/sound and tests/warn/sound (deterministic:
run it again and nothing changes). Python's standard library only."""
import math
import struct
import wave
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def beep(path: Path, seconds=0.5, rate=8000, hz=440.0):
    """A quiet sine, 16-bit mono."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        n = int(seconds * rate)
        w.writeframes(b"".join(struct.pack("<h", round(8000 * math.sin(2 * math.pi * hz * i / rate))) for i in range(n)))


for folder in ["tests/bad/sound", "tests/warn/sound"]:
    beep(ROOT / folder / "beep.wav")
(ROOT / "tests/bad/sound/not_audio.wav").write_text("these are words, not a sound\n")
(ROOT / "tests/bad/sound/line.dat").write_text("MohoSwitch1\n1 rest\n3 AI\n5 MBP\n7 E\n9 rest\n")
(ROOT / "tests/bad/sound/broken.dat").write_text("MohoSwitch1\n1 rest\n3 AI E\n")
(ROOT / "tests/bad/sound/notes.txt").write_text("say the line slowly\n")
(ROOT / "tests/warn/sound/line.tsv").write_text("0.00\tX\n0.25\tB\n0.50\tC\n1.00\tX\n")
