#!/usr/bin/env python3
"""Seed corpora for the libFuzzer harnesses (tests/fuzz/harness), from the project's own data only.

    scripts/fuzz-seeds.py BUILD_DIR OUT_DIR

BUILD_DIR is a fuzz build (scripts/fuzz.sh makes one): its fuzz/make_seeds writes the valid inputs
made from lib/synth (small encodes of every harness's input kind), its bin/strata compresses the
samples/ animations (at a coarse error, ~20 KB each), and gltfpack (when installed) adds
EXT_meshopt_compression variants of the plain glTF seeds; the cli harness starts from the glTF
reader's seeds. Then every seed gets truncated and bit-flipped variants (a fixed random generator:
the same corpus on every run).
OUT_DIR/<harness>/ is replaced.
"""
import hashlib
import random
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Bytes at the start of an input that select how it is read (entry_points.h): kept as they are.
PREFIX = {"stream": 2, "mesh_text": 1, "point_cache": 1}


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def variants(path, harness):
    data = path.read_bytes()
    keep = PREFIX.get(harness, 0)
    if len(data) <= keep + 4:
        return
    rng = random.Random(hashlib.sha256(path.name.encode()).digest())
    body = len(data) - keep
    for i in range(2):  # truncations
        cut = keep + rng.randrange(1, body)
        (path.parent / f"{path.name}.trunc{i}").write_bytes(data[:cut])
    for i in range(3):  # 1, 4 and 16 flipped bits
        b = bytearray(data)
        for _ in range(4 ** i):
            pos = keep + rng.randrange(body)
            b[pos] ^= 1 << rng.randrange(8)
        (path.parent / f"{path.name}.flip{i}").write_bytes(bytes(b))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    build, out = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
    if out.exists():
        shutil.rmtree(out)
    run([str(build / "fuzz" / "make_seeds"), str(out)])
    # samples/, compressed: container, C API and (Draco, extension passed through) glTF seeds.
    tmp = out / "tmp"
    tmp.mkdir()
    strata = str(build / "bin" / "strata")
    for sample in sorted((ROOT / "samples").glob("*.glb")):
        compressed = tmp / sample.name
        run([strata, "encode", str(sample), "-o", str(compressed), "--error", "0.5"])
        for h in ("container", "c_api", "gltf"):
            shutil.copy(compressed, out / h / f"sample-{sample.name}")
    # EXT_meshopt_compression (gltfpack -c) of the plain seeds: the meshopt decoder's input.
    if shutil.which("gltfpack"):
        for plain in sorted((out / "gltf").glob("*.glb")):
            if plain.name.startswith("sample-") or "-" in plain.stem:
                continue
            packed = out / "gltf" / f"meshopt-{plain.name}"
            subprocess.run(["gltfpack", "-i", str(plain), "-o", str(packed), "-c", "-noq"], check=False,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    shutil.rmtree(tmp)
    # The CLI path reads the same files as the glTF reader: plain ones (encoded) and compressed.
    shutil.copytree(out / "gltf", out / "cli")
    for harness_dir in sorted(p for p in out.iterdir() if p.is_dir()):
        for seed in sorted(harness_dir.iterdir()):
            variants(seed, harness_dir.name)
        print(f"{harness_dir.name}: {len(list(harness_dir.iterdir()))} seeds")


if __name__ == "__main__":
    main()
