#!/usr/bin/env python3
"""strata encode --error KG and gltfpack -cc side by side on the real sequences.

For each sequence: strata's whole .glb at the target KG, and gltfpack -cc at the smallest -vp
whose KG error is within the target. gltfpack reorders vertices (and drops unreferenced ones), so
its error is measured after mapping its vertices back to the input's: the mapping comes from a
-vp 16 gltfpack run of the same input, matched by each vertex's positions in three frames,
and is used only for runs whose triangle list is identical to that run's (so vertex i is the same
vertex in both). gltfpack's one-hot weights animation is counted (it is part of what ships).

usage: scripts/compare-gltfpack.py [--data DIR] [--strata BIN] [--kg 0.15] [sequence.glb ...]
"""
import argparse
import json
import math
import os
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stderr}")
    return r.stdout


def glb_json(path):
    with open(path, 'rb') as f:
        d = f.read(20)
        n = struct.unpack('<I', d[12:16])[0]
        return json.loads(f.read(n))


def export(strata, glb, out):
    """Frames of the first animated primitive as (indices, [frame positions]) via strata export."""
    os.makedirs(out, exist_ok=True)
    run([strata, 'export', glb, '-o', out])
    files = sorted(f for f in os.listdir(out) if f.endswith('.obj'))
    frames, faces = [], None
    for name in files:
        pos, tri = [], []
        with open(os.path.join(out, name)) as f:
            for line in f:
                if line.startswith('v '):
                    pos.extend(float(x) for x in line.split()[1:4])
                elif line.startswith('f ') and faces is None:
                    tri.extend(int(x.split('/')[0]) - 1 for x in line.split()[1:4])
        frames.append(pos)
        if faces is None:
            faces = tri
    return faces, frames


def node_transform(glb):
    """gltfpack puts the dequantization of positions in the mesh node's scale and translation."""
    j = glb_json(glb)
    for n in j.get('nodes', []):
        if 'mesh' in n:
            return n.get('scale', [1, 1, 1]), n.get('translation', [0, 0, 0])
    return [1, 1, 1], [0, 0, 0]


def kg(original, decoded, mapping):
    """Karni-Gotsman error (percent) with decoded vertex i = original vertex mapping[i]."""
    err = spread = 0.0
    V = len(original[0]) // 3
    for a, b in zip(original, decoded):
        c = [sum(a[k::3]) / V for k in range(3)]
        for v in range(V):
            for k in range(3):
                spread += (a[3 * v + k] - c[k]) ** 2
        for i, v in enumerate(mapping):
            for k in range(3):
                err += (a[3 * v + k] - b[3 * i + k]) ** 2
        # Vertices gltfpack dropped (unreferenced) are not shown and not counted.
    return 100.0 * (err / spread) ** 0.5


def weights_bytes(glb):
    """Bytes of the weights animation outputs as stored (meshopt-compressed views included)."""
    j = glb_json(glb)
    total = 0
    for a in j.get('animations', []):
        for ch in a['channels']:
            if ch['target'].get('path') != 'weights':
                continue
            acc = j['accessors'][a['samplers'][ch['sampler']]['output']]
            view = j['bufferViews'][acc['bufferView']]
            ext = view.get('extensions', {}).get('EXT_meshopt_compression')
            total += ext['byteLength'] if ext else view['byteLength']
    return total


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--data', default=os.path.join(HERE, '..', '..', 'shared', 'data'))
    ap.add_argument('--strata', default=os.path.join(HERE, '..', 'build', 'bin', 'strata'))
    ap.add_argument('--kg', type=float, default=0.15)
    ap.add_argument('sequences', nargs='*', default=['chicken.glb', 'cow.glb'])
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix='strata-gltfpack-')
    for name in a.sequences:
        src = os.path.join(a.data, name)
        if not os.path.exists(src):
            print(f'{name}: not found in {a.data}, skipped')
            continue
        stem = os.path.splitext(name)[0]
        ours = os.path.join(tmp, stem + '.strata.glb')
        s = json.loads(run([a.strata, 'encode', src, '-o', ours, '--error', str(a.kg), '--json']))
        faces0, original = export(a.strata, src, os.path.join(tmp, stem + '-in'))
        V, F = len(original[0]) // 3, len(original)

        # The mapping from the highest-precision gltfpack run (-vp 16): each of its vertices is the
        # input vertex nearest in frames 0, F/2 and F-1 (a spatial hash on frame 0 finds candidates).
        ref = os.path.join(tmp, stem + '.ref.glb')
        run(['gltfpack', '-i', src, '-o', ref, '-cc', '-vp', '16'])
        ref_faces, ref_frames = export(a.strata, ref, os.path.join(tmp, stem + '-ref'))
        scale, trans = node_transform(ref)
        ref_frames = [[p * scale[i % 3] + trans[i % 3] for i, p in enumerate(fr)] for fr in ref_frames]
        keys = (0, F // 2, F - 1)
        lo = [min(original[0][k::3]) for k in range(3)]
        hi = [max(original[0][k::3]) for k in range(3)]
        cell = max(h - l for h, l in zip(hi, lo)) / 256
        grid = {}
        for v in range(V):
            c = tuple(int((original[0][3 * v + k] - lo[k]) // cell) for k in range(3))
            grid.setdefault(c, []).append(v)
        mapping = []
        for i in range(len(ref_frames[0]) // 3):
            c = tuple(int((ref_frames[0][3 * i + k] - lo[k]) // cell) for k in range(3))
            best_v, best_d = None, None
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    for dz in (-1, 0, 1):
                        for v in grid.get((c[0] + dx, c[1] + dy, c[2] + dz), ()):
                            d = sum((original[f][3 * v + k] - ref_frames[f][3 * i + k]) ** 2 for f in keys for k in range(3))
                            if best_d is None or d < best_d:
                                best_v, best_d = v, d
            if best_v is None:
                sys.exit(f'{name}: gltfpack vertex {i} has no input vertex nearby')
            mapping.append(best_v)

        points = []
        for vp in range(10, 17):
            out = os.path.join(tmp, f'{stem}.gltfpack{vp}.glb')
            run(['gltfpack', '-i', src, '-o', out, '-cc', '-vp', str(vp)])
            faces, frames = export(a.strata, out, os.path.join(tmp, f'{stem}-vp{vp}'))
            if faces != ref_faces:
                print(f'  -vp {vp}: triangle list differs from the reference run, not measured')
                continue
            scale, trans = node_transform(out)
            frames = [[p * scale[i % 3] + trans[i % 3] for i, p in enumerate(fr)] for fr in frames]
            e = kg(original, frames, mapping)
            size = os.path.getsize(out)
            print(f'  gltfpack -cc -vp {vp}: {size} bytes, {8 * size / (V * F):.2f} bpvf, KG {e:.4f}, '
                  f'weights animation {weights_bytes(out)} bytes')
            points.append((vp, size, e, weights_bytes(out)))
            if e <= a.kg:
                break
        ours_bytes = s['output_bytes']
        print(f'{name}: {V} vertices, {F} frames, target KG {a.kg}')
        print(f'  strata: {ours_bytes} bytes, {8 * ours_bytes / (V * F):.3f} bpvf, KG {s["kg"]:.4f}')
        # gltfpack's size at exactly the target KG: interpolated in log(KG) between the runs that
        # bracket it (as the anchors table does).
        below = [p for p in points if p[2] <= a.kg]
        above = [p for p in points if p[2] > a.kg]
        if below and above:
            (v1, s1, e1, w1), (v2, s2, e2, w2) = above[-1], below[0]
            t = math.log(e1 / a.kg) / math.log(e1 / e2)
            size = s1 + t * (s2 - s1)
            w = w1 + t * (w2 - w1)
            print(f'  gltfpack -cc at KG {a.kg} (between -vp {v1} and {v2}): {size:.0f} bytes, '
                  f'{8 * size / (V * F):.2f} bpvf (weights animation {w:.0f} bytes, {8 * w / (V * F):.2f} bpvf)')
            print(f'  ratio gltfpack / strata: {size / ours_bytes:.2f} (target >= 5); '
                  f'strata target {8 * size / 5 / (V * F):.2f} bpvf')
        elif below:
            vp, size, e, w = below[0]
            print(f'  gltfpack -cc -vp {vp} (coarsest measured) KG {e:.4f}: {size} bytes; ratio {size / ours_bytes:.2f}')
        else:
            print(f'  gltfpack -cc: no -vp up to 16 reaches KG {a.kg}')


if __name__ == '__main__':
    main()
