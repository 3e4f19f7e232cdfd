#!/usr/bin/env python3
"""Where the bytes of a glTF/GLB file go: JSON and each kind of binary data, by what uses it.

Every bufferView is put in one category by its first user (Draco, the STRATA stream header or
layers, an image, an animation sampler's input or output by target path, a skin, a vertex
attribute, indices, a morph target, sparse data) and counted with its stored size (an
EXT_meshopt_compression view counts its compressed bytes, its uncompressed fallback none).
External images and .bin files count as their bytes on disk.

usage: scripts/gltf_bytes.py FILE [FILE ...]     (prints one JSON object per file)
"""
import json
import os
import struct
import sys


def read(path):
    """(json, bytes of the JSON) of a .glb (its JSON chunk) or .gltf (the whole file)."""
    data = open(path, 'rb').read()
    if data[:4] == b'glTF':
        n = struct.unpack('<I', data[12:16])[0]
        return json.loads(data[20:20 + n]), n
    return json.loads(data), len(data)


def categories(j):
    """Category name of each bufferView."""
    cat = {}

    def mark(view, name):
        if view is not None and view not in cat:
            cat[view] = name

    accessor_use = {}

    def use(acc, name):
        if acc is not None and acc not in accessor_use:
            accessor_use[acc] = name

    for m in j.get('meshes', []):
        for p in m.get('primitives', []):
            ext = p.get('extensions', {})
            if 'KHR_draco_mesh_compression' in ext:
                mark(ext['KHR_draco_mesh_compression'].get('bufferView'), 'draco')
            if 'STRATA_morph_compression' in ext:
                s = ext['STRATA_morph_compression']
                mark(s.get('header'), 'strata header')
                for v in s.get('layers', []):
                    mark(v, 'strata layers')
                for v in s.get('normals', {}).get('bufferViews', []) if isinstance(s.get('normals'), dict) else []:
                    mark(v, 'strata normals')
            for a in p.get('attributes', {}).values():
                use(a, 'vertex attributes')
            use(p.get('indices'), 'indices')
            for t in p.get('targets', []):
                for a in t.values():
                    use(a, 'morph targets')
    for anim in j.get('animations', []):
        paths = {}
        for ch in anim.get('channels', []):
            paths.setdefault(ch.get('sampler'), ch.get('target', {}).get('path'))
        for i, s in enumerate(anim.get('samplers', [])):
            use(s.get('input'), 'animation input')
            use(s.get('output'), 'animation ' + str(paths.get(i)))
    for s in j.get('skins', []):
        use(s.get('inverseBindMatrices'), 'skins')
    for img in j.get('images', []):
        mark(img.get('bufferView'), 'images')
    for i, a in enumerate(j.get('accessors', [])):
        name = accessor_use.get(i, 'other')
        mark(a.get('bufferView'), name)
        sp = a.get('sparse')
        if sp:
            mark(sp.get('indices', {}).get('bufferView'), name)
            mark(sp.get('values', {}).get('bufferView'), name)
    return cat


def breakdown(path):
    j, json_bytes = read(path)
    out = {'file': os.path.basename(path), 'bytes': os.path.getsize(path), 'json': json_bytes}
    cat = categories(j)
    parts = {}
    # EXT_meshopt_compression fallback buffers hold no bytes of their own.
    fallback = {i for i, b in enumerate(j.get('buffers', []))
                if b.get('extensions', {}).get('EXT_meshopt_compression', {}).get('fallback')}
    for i, v in enumerate(j.get('bufferViews', [])):
        name = cat.get(i, 'unreferenced')
        mo = v.get('extensions', {}).get('EXT_meshopt_compression')
        if mo:
            size = mo['byteLength']
            name += ' (meshopt)'
        elif v.get('buffer') in fallback:
            continue
        else:
            size = v['byteLength']
        parts[name] = parts.get(name, 0) + size
    base = os.path.dirname(path)
    external = 0
    for kind in ('buffers', 'images'):
        for x in j.get(kind, []):
            u = x.get('uri')
            if u and not u.startswith('data:'):
                f = os.path.join(base, u)
                if os.path.exists(f):
                    external += os.path.getsize(f)
                    if kind == 'images':
                        parts['images'] = parts.get('images', 0) + os.path.getsize(f)
    out['total'] = out['bytes'] + external
    out['parts'] = dict(sorted(parts.items(), key=lambda kv: -kv[1]))
    out['padding and headers'] = out['total'] - out['json'] - sum(parts.values())
    return out


if __name__ == '__main__':
    for p in sys.argv[1:]:
        print(json.dumps(breakdown(p)))
