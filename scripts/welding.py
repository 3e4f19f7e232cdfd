#!/usr/bin/env python3
"""Regenerates results/welding.md: what welding split vertices (spec/STRATA_morph_compression,
"Welded vertices") does to the files of ../shared/data/gltf-samples with morph animation and to a
generated triangle soup, at strata encode's default settings.

Usage: scripts/welding.py [--strata build/bin/strata] [--data ../shared/data]

Each file is encoded twice, with `--no-weld` (every glTF vertex coded, as before welding existed)
and without (each distinct trajectory once, plus the weld map). The soup is samples/closed-deform.glb
with every triangle given vertices of its own (exported to OBJ frames, split, imported again).
Everything printed comes from this run.
"""
import argparse, json, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = ["AnimatedMorphCube/AnimatedMorphCube.gltf", "AnimatedMorphSphere/AnimatedMorphSphere.gltf",
           "MorphPrimitivesTest/MorphPrimitivesTest.gltf", "MorphStressTest/MorphStressTest.gltf",
           "SimpleMorph/SimpleMorph.gltf", "RobotExpressive/RobotExpressive.glb", "Horse/Horse.glb"]
SEQUENCES = ["chicken.glb", "cow.glb", "dance.glb", "horse-gallop.glb"]  # in --data itself


def encode(strata, path, out, flags):
    r = subprocess.run([strata, "encode", path, "-o", out, "--json"] + flags, check=True, capture_output=True, text=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def make_soup(strata, work):
    """closed-deform.glb as a triangle soup: every triangle with three vertices of its own."""
    frames, soup = os.path.join(work, "frames"), os.path.join(work, "soup-frames")
    subprocess.run([strata, "export", os.path.join(ROOT, "samples", "closed-deform.glb"), "-o", frames],
                   check=True, capture_output=True)
    os.makedirs(soup, exist_ok=True)
    for name in sorted(os.listdir(frames)):
        vertices, faces = [], []
        for line in open(os.path.join(frames, name)):
            if line.startswith("v "):
                vertices.append(line)
            elif line.startswith("f "):
                faces.append([int(t.split("/")[0]) for t in line.split()[1:]])
        with open(os.path.join(soup, name), "w") as out:
            for f in faces:
                out.writelines(vertices[i - 1] for i in f)
            for t in range(len(faces)):
                out.write("f %d %d %d\n" % (3 * t + 1, 3 * t + 2, 3 * t + 3))
    path = os.path.join(work, "closed-deform-soup.glb")
    subprocess.run([strata, "import", soup, "-o", path, "--fps", "30"], check=True, capture_output=True)
    return path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--strata", default=os.path.join(ROOT, "build", "bin", "strata"))
    ap.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data"))
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="strata-welding-")
    files = [(os.path.basename(p).rsplit(".", 1)[0], os.path.join(a.data, "gltf-samples", p)) for p in SAMPLES]
    files += [(p.rsplit(".", 1)[0], os.path.join(a.data, p)) for p in SEQUENCES]
    files = [(n, p) for n, p in files if os.path.exists(p)]
    files.append(("closed-deform as a triangle soup (generated)", make_soup(a.strata, work)))
    rows = []
    for name, path in files:
        split = encode(a.strata, path, os.path.join(work, "split.glb"), ["--no-weld"])
        welded = encode(a.strata, path, os.path.join(work, "welded.glb"), [])
        sp, wp = split["primitives"], welded["primitives"]
        rows.append("| %s | %s | %s | %s -> %s | %d -> %d | %d | %d -> **%d** (%.0f%%) | %.4f / %.3g -> %.4f / %.3g |" % (
            name, sum(p["vertices"] for p in wp), sum(p["points"] for p in wp),
            "+".join(str(p["layers"]) for p in sp), "+".join(str(p["layers"]) for p in wp),
            sum(p["header_bytes"] + sum(p["layer_bytes"]) for p in sp),
            sum(p["header_bytes"] + sum(p["layer_bytes"]) for p in wp), sum(p["weld_map_bytes"] for p in wp),
            split["output_bytes"], welded["output_bytes"], 100.0 * (welded["output_bytes"] / split["output_bytes"] - 1),
            split["kg"], split["max_abs"], welded["kg"], welded["max_abs"]))
    text = ["# Welding split vertices", "",
            "Regenerate with `scripts/welding.py` (strata at `build/bin/strata`, data in `../shared/data`).", "",
            "Every morph-animated file of `gltf-samples` and a generated triangle soup, encoded at the default",
            "settings (`strata encode IN -o OUT`) with `--no-weld` (every glTF vertex coded; the same bytes as",
            "before welding existed) and without it (each distinct position trajectory once, spec:",
            "*Welded vertices*). Vertices and points summed over a file's animated primitives; layers per",
            "primitive; stream = header + layer chunks; the weld map is its own bufferView; file = the whole",
            "output .glb (Draco, JSON, animations and static meshes included, unchanged by welding).", "",
            "| file | glTF vertices | stream points | layers | stream bytes | weld map bytes | file bytes | KG / max error |",
            "|---|---|---|---|---|---|---|---|"] + rows + ["",
            "The error stays within the same bound (the step does not change). Without welding the stream codes",
            "every copy and lists it in its copy table (8 bytes per copy in the header), and the decomposition",
            "sees the surface torn at every split: a triangle soup is a single layer of isolated triangles.",
            "The encoder welds only where the weld map is smaller than that copy table (chicken's one copy",
            "keeps it), so the sequences code exactly as before.", ""]
    out = os.path.join(ROOT, "results", "welding.md")
    with open(out, "w") as f:
        f.write("\n".join(text))
    print("wrote " + out)


if __name__ == "__main__":
    sys.exit(main())
