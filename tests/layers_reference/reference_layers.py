#!/usr/bin/env python3
"""Independent reference implementation of spec/layers.md (the strata layer decomposition).

Written from the text of the spec, with Python's sets and dicts and none of the library's data
structures, to check that the spec says enough to reproduce the library's output exactly.
Python 3 standard library only.

  reference_layers.py cli --strata PATH/TO/strata [--layers auto,3,...] FILE.glb...
      runs `strata layers FILE --json --layers X`, decomposes the same primitives here (the GLB is
      parsed here too) and compares every field the CLI prints.
  reference_layers.py compare CASES.json
      CASES.json = [{"name", "vertex_count", "indices", "layer_count", "expected": {...} or
      "error": true}]: decomposes every case and compares it with "expected" (the fields of
      decompose(): layer_count, layer_of_vertex, vertices, neighbours, lod_triangles), or checks
      that the spec refuses the input when "error" is set.
  reference_layers.py dump FILE.glb [--layers X]
      prints the reference decomposition of every primitive as JSON lines.

Exit status 0 when everything matches, 1 on the first mismatch (described on stderr), 2 on usage
or input errors.
"""

import collections
import json
import struct
import subprocess
import sys
import time


class SpecError(Exception):
    """The spec refuses the input (section 2)."""


# ---------------------------------------------------------------------------------------------
# Section 1: conventions.

def canonical_triangle(t):
    """Rotation of t that puts its smallest index first (orientation kept)."""
    a, b, c = t
    m = min(t)
    if a == m:
        return (a, b, c)
    if b == m:
        return (b, c, a)
    return (c, a, b)


def canonical_order(triangles):
    return sorted(canonical_triangle(t) for t in triangles)


class Connectivity:
    """A multiset of oriented triangles with vertex adjacency, valences and stars."""

    def __init__(self, vertex_count, triangles=()):
        self.triangles = {}  # id -> (a, b, c), live triangles only
        self.next_id = 0
        self.star = [set() for _ in range(vertex_count)]
        self.edge_uses = collections.Counter()  # (low, high) -> triangles using the edge
        self.neighbours = [set() for _ in range(vertex_count)]
        self.vertex_sets = collections.Counter()  # sorted vertex triple -> live triangles on it
        for t in triangles:
            self.add(t)

    def add(self, t):
        tid = self.next_id
        self.next_id += 1
        self.triangles[tid] = t
        for x in t:
            self.star[x].add(tid)
        for i in range(3):
            e = tuple(sorted((t[i], t[(i + 1) % 3])))
            if self.edge_uses[e] == 0:
                self.neighbours[e[0]].add(e[1])
                self.neighbours[e[1]].add(e[0])
            self.edge_uses[e] += 1
        self.vertex_sets[tuple(sorted(t))] += 1
        return tid

    def remove(self, tid):
        t = self.triangles.pop(tid)
        for x in t:
            self.star[x].discard(tid)
        for i in range(3):
            e = tuple(sorted((t[i], t[(i + 1) % 3])))
            self.edge_uses[e] -= 1
            if self.edge_uses[e] == 0:
                del self.edge_uses[e]
                self.neighbours[e[0]].discard(e[1])
                self.neighbours[e[1]].discard(e[0])
        self.vertex_sets[tuple(sorted(t))] -= 1

    def valence(self, v):
        return len(self.neighbours[v])

    def adjacent(self, u, w):
        return w in self.neighbours[u]

    def has_triangle_on(self, a, b, c):
        return self.vertex_sets[tuple(sorted((a, b, c)))] > 0

    def live_triangles(self):
        return [self.triangles[tid] for tid in sorted(self.triangles)]


# ---------------------------------------------------------------------------------------------
# Section 5.2: the centre test and the ring.

def fan(conn, v):
    """Returns (ring, closed) when v passes the centre test, else None."""
    link = []
    for tid in conn.star[v]:
        t = conn.triangles[tid]
        i = t.index(v)
        link.append((t[(i + 1) % 3], t[(i + 2) % 3]))
    k = len(link)
    tails = [a for a, _ in link]
    heads = [b for _, b in link]
    if len(set(tails)) != k or len(set(heads)) != k:
        return None
    successor = dict(link)
    head_set = set(heads)
    starts = [a for a in tails if a not in head_set]
    if not starts:
        ring = [min(tails)]
        x = successor[ring[0]]
        while x != ring[0]:
            ring.append(x)
            x = successor[x]
        if len(ring) != k:  # several cycles
            return None
        closed = True
    elif len(starts) == 1:
        ring = [starts[0]]
        while ring[-1] in successor:
            ring.append(successor[ring[-1]])
        if len(ring) != k + 1:  # a path plus cycles
            return None
        closed = False
    else:
        return None
    if not 3 <= len(ring) <= 6:
        return None
    return ring, closed


# ---------------------------------------------------------------------------------------------
# Section 5.4: candidate re-triangulations, in table order.

def candidates(d, closed):
    fans = 1 if d == 3 else 2 if d == 4 else d
    out = []
    for k in range(fans):
        out.append([(k, (k + i) % d, (k + i + 1) % d) for i in range(1, d - 1)])
    if closed and d == 6:
        for s in range(2):
            out.append([(s, s + 1, s + 2), (s + 2, s + 3, s + 4), (s + 4, (s + 5) % 6, s), (s, s + 2, s + 4)])
    return out


def sides(d, closed):
    s = {(i, i + 1) for i in range(d - 1)}
    if closed:
        s.add((0, d - 1))
    return s


def new_edges(candidate, d, closed):
    hole_sides = sides(d, closed)
    edges = set()
    for t in candidate:
        for i in range(3):
            e = tuple(sorted((t[i], t[(i + 1) % 3])))
            if e not in hole_sides:
                edges.add(e)
    return edges


# ---------------------------------------------------------------------------------------------
# Section 5: one round.

def run_round(triangles, vertex_count):
    conn = Connectivity(vertex_count, triangles)

    # 5.1 Conquest.
    visited = [False] * vertex_count
    tagged = set()
    centres = []
    for seed in range(vertex_count):
        if visited[seed]:
            continue
        visited[seed] = True
        queue = collections.deque([seed])
        while queue:
            v = queue.popleft()
            if 3 <= conn.valence(v) <= 6 and not (conn.star[v] & tagged):
                found = fan(conn, v)
                if found:
                    tagged |= conn.star[v]
                    centres.append((v, found[0], found[1], frozenset(conn.star[v])))
            for w in sorted(conn.neighbours[v]):
                if not visited[w]:
                    visited[w] = True
                    queue.append(w)

    # 5.3 Removal, on the current connectivity.
    removed, rings = [], []
    for v, ring, closed, star in centres:
        # The spec's informative claim: the star is untouched by earlier removals of the round.
        assert conn.star[v] == star, "star of centre %d changed during its round" % v
        d = len(ring)
        best, best_cost = None, None
        for cand in candidates(d, closed):
            edges = new_edges(cand, d, closed)
            if any(conn.adjacent(ring[p], ring[q]) for p, q in edges):
                continue
            if closed and d == 3 and conn.has_triangle_on(*ring):
                continue
            delta = [-1] * d
            for p, q in edges:
                delta[p] += 1
                delta[q] += 1
            cost = sum(abs(conn.valence(ring[i]) + delta[i] - 6) for i in range(d))
            if best is None or cost < best_cost:
                best, best_cost = cand, cost
        if best is None:
            continue
        for tid in star:
            conn.remove(tid)
        for t in best:
            conn.add(tuple(ring[p] for p in t))
        removed.append(v)
        rings.append(ring)
    return removed, rings, conn.live_triangles()


# ---------------------------------------------------------------------------------------------
# Section 7: the base layer.

def base_traversal(lod1, vertex_count, in_base):
    tris = canonical_order(lod1)
    on_vertex = [[] for _ in range(vertex_count)]
    for i, t in enumerate(tris):
        for x in t:
            on_vertex[x].append(i)  # ascending
    order, position = [], {}
    visited = [False] * len(tris)
    for seed in range(len(tris)):
        if visited[seed]:
            continue
        visited[seed] = True
        queue = collections.deque([seed])
        while queue:
            t = tris[queue.popleft()]
            for x in t:
                if x not in position:
                    position[x] = len(order)
                    order.append(x)
            for x, y in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                for u in sorted(set(on_vertex[x]) & set(on_vertex[y])):
                    if not visited[u]:
                        visited[u] = True
                        queue.append(u)
    for v in range(vertex_count):
        if in_base[v] and v not in position:
            position[v] = len(order)
            order.append(v)
    adjacent = [set() for _ in range(vertex_count)]
    for t in tris:
        for x in t:
            for y in t:
                if x != y:
                    adjacent[x].add(y)
    neighbours = {}
    for v in order:
        earlier = [w for w in adjacent[v] if position[w] < position[v]]
        neighbours[v] = sorted(earlier, key=lambda w: position[w])
    return order, neighbours


# ---------------------------------------------------------------------------------------------
# Sections 2, 3, 4, 6: the decomposition.

def decompose(indices, vertex_count, requested):
    if not 0 <= requested <= 255:
        raise SpecError("layer count out of range")
    if len(indices) % 3:
        raise SpecError("index count not a multiple of 3")
    if any(not 0 <= i < vertex_count for i in indices):
        raise SpecError("index out of range")
    if len(indices) // 3 > 2 ** 28:
        raise SpecError("too many triangles")
    if vertex_count >= 2 ** 32 - 1:
        raise SpecError("too many vertices")

    triangles = [tuple(indices[i:i + 3]) for i in range(0, len(indices), 3)]
    t0 = [t for t in triangles if len(set(t)) == 3]
    levels = [t0]
    rounds = []
    remaining = len({x for t in t0 for x in t})
    target = 12 if requested == 0 else requested
    while len(levels) < target:
        if requested == 0 and remaining < 32:
            break
        removed, rings, after = run_round(levels[-1], vertex_count)
        if requested == 0 and 20 * len(removed) < remaining:
            break
        remaining -= len(removed)
        levels.append(after)
        rounds.append((removed, rings))

    L = len(levels)
    layer = [1] * vertex_count
    vertices = [[] for _ in range(L)]
    neighbours = [None] * vertex_count
    for k, (removed, rings) in enumerate(rounds, start=1):
        l = L - k + 1
        vertices[l - 1] = list(removed)
        for v, ring in zip(removed, rings):
            layer[v] = l
            neighbours[v] = list(ring)
    lods = [levels[L - l] for l in range(1, L + 1)]
    order, base_neighbours = base_traversal(lods[0], vertex_count, [x == 1 for x in layer])
    vertices[0] = order
    for v in order:
        neighbours[v] = base_neighbours[v]
    return {
        "layer_count": L,
        "layer_of_vertex": layer,
        "vertices": vertices,
        "neighbours": neighbours,
        "lod_triangles": [canonical_order(lod) for lod in lods],
    }


# ---------------------------------------------------------------------------------------------
# GLB reading: just what the samples use (GLB 2, one BIN chunk, indices of 8/16/32 bits).

def read_glb_primitives(path):
    """[(mesh, primitive, vertex_count, indices)] for every primitive `strata layers` reports:
    triangle primitives (mode 4) with at least one POSITION morph target, in mesh/primitive order."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 20 or data[:4] != b"glTF":
        raise ValueError(path + ": not a GLB file")
    version, length = struct.unpack_from("<II", data, 4)
    if version != 2 or length > len(data):
        raise ValueError(path + ": unsupported GLB version or truncated file")
    offset, doc, binary = 12, None, b""
    while offset + 8 <= length:
        chunk_length, chunk_type = struct.unpack_from("<II", data, offset)
        body = data[offset + 8:offset + 8 + chunk_length]
        if len(body) != chunk_length:
            raise ValueError(path + ": truncated chunk")
        if chunk_type == 0x4E4F534A:
            doc = json.loads(body.decode("utf-8"))
        elif chunk_type == 0x004E4942:
            binary = body
        offset += 8 + ((chunk_length + 3) & ~3)
    if doc is None:
        raise ValueError(path + ": no JSON chunk")
    accessors = doc.get("accessors", [])
    views = doc.get("bufferViews", [])

    def read_indices(index):
        acc = accessors[index]
        if "sparse" in acc or "bufferView" not in acc:
            raise ValueError(path + ": sparse or view-less index accessors are not supported here")
        view = views[acc["bufferView"]]
        if view.get("buffer", 0) != 0 or "uri" in doc["buffers"][0]:
            raise ValueError(path + ": only the GLB binary chunk is supported here")
        size, code = {5121: (1, "B"), 5123: (2, "H"), 5125: (4, "I")}[acc["componentType"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        count = acc["count"]
        if start + size * count > view.get("byteOffset", 0) + view["byteLength"] or start + size * count > len(binary):
            raise ValueError(path + ": index accessor outside its buffer view")
        return list(struct.unpack_from("<%d%s" % (count, code), binary, start))

    out = []
    for m, mesh in enumerate(doc.get("meshes", [])):
        for p, prim in enumerate(mesh.get("primitives", [])):
            targets = prim.get("targets")
            if not targets or not any("POSITION" in t for t in targets):
                continue
            if prim.get("mode", 4) != 4:
                continue
            vertex_count = accessors[prim["attributes"]["POSITION"]]["count"]
            if "indices" in prim:
                indices = read_indices(prim["indices"])
            else:
                indices = list(range(vertex_count))
            out.append((m, p, vertex_count, indices))
    return out


# ---------------------------------------------------------------------------------------------
# Comparison.

class Mismatch(Exception):
    pass


def compare_list(what, ours, theirs):
    if ours == theirs:
        return
    if not isinstance(ours, list) or not isinstance(theirs, list):
        raise Mismatch("%s: reference %r, library %r" % (what, ours, theirs))
    if len(ours) != len(theirs):
        raise Mismatch("%s: reference has %d entries, library %d" % (what, len(ours), len(theirs)))
    for i, (a, b) in enumerate(zip(ours, theirs)):
        if a != b:
            raise Mismatch("%s[%d]: reference %r, library %r" % (what, i, a, b))


def flat_canonical(flat):
    return canonical_order([tuple(flat[i:i + 3]) for i in range(0, len(flat), 3)])


def compare_result(name, ref, lib, fields):
    compare_list(name + ": layer_count", ref["layer_count"], lib["layer_count"])
    if "layer_of_vertex" in fields:
        compare_list(name + ": layer_of_vertex", ref["layer_of_vertex"], lib["layer_of_vertex"])
    if "vertices" in fields:
        for l in range(ref["layer_count"]):
            compare_list("%s: vertices of layer %d" % (name, l + 1), ref["vertices"][l], lib["vertices"][l])
    if "base_order" in fields:
        compare_list(name + ": base_order", ref["vertices"][0], lib["base_order"])
    if "layer_vertices" in fields:
        compare_list(name + ": layer_vertices", [len(x) for x in ref["vertices"]], lib["layer_vertices"])
    if "neighbours" in fields:
        for v, (a, b) in enumerate(zip(ref["neighbours"], lib["neighbours"])):
            compare_list("%s: neighbours of vertex %d (layer %d)" % (name, v, ref["layer_of_vertex"][v]), a, b)
        compare_list(name + ": neighbours (count)", len(ref["neighbours"]), len(lib["neighbours"]))
    if "lod_triangles" in fields:
        for l in range(ref["layer_count"]):
            ours = ref["lod_triangles"][l]
            theirs = flat_canonical(lib["lod_triangles"][l])
            if ours != theirs:
                extra = sorted(set(ours) - set(theirs))[:5]
                missing = sorted(set(theirs) - set(ours))[:5]
                raise Mismatch("%s: LOD %d triangles differ (%d vs %d; only in reference %r, only in library %r)"
                               % (name, l + 1, len(ours), len(theirs), extra, missing))


CLI_FIELDS = ("layer_of_vertex", "base_order", "layer_vertices", "neighbours", "lod_triangles")
FULL_FIELDS = ("layer_of_vertex", "vertices", "neighbours", "lod_triangles")


def run_cli(strata, files, settings):
    checked = 0
    for path in files:
        prims = read_glb_primitives(path)
        for setting in settings:
            started = time.time()
            proc = subprocess.run([strata, "layers", path, "--json", "--layers", setting],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
            if proc.returncode != 0:
                raise Mismatch("%s --layers %s: strata failed: %s" % (path, setting, proc.stderr.strip()))
            lines = [json.loads(line) for line in proc.stdout.splitlines() if line.strip()]
            compare_list(path + ": primitive count", len(prims), len(lines))
            for (m, p, vertex_count, indices), lib in zip(prims, lines):
                name = "%s mesh %d primitive %d --layers %s" % (path, m, p, setting)
                compare_list(name + ": mesh/primitive", [m, p], [lib["mesh"], lib["primitive"]])
                compare_list(name + ": vertex_count", vertex_count, lib["vertex_count"])
                ref = decompose(indices, vertex_count, 0 if setting == "auto" else int(setting))
                compare_result(name, ref, lib, CLI_FIELDS)
                checked += 1
                print("ok  %s: %d vertices, %d layers (%s) [%.2f s]"
                      % (name, vertex_count, ref["layer_count"], " ".join(str(len(x)) for x in ref["vertices"]),
                         time.time() - started))
    return checked


def run_cases(path):
    with open(path) as f:
        cases = json.load(f)
    for case in cases:
        name = case["name"]
        try:
            ref = decompose(case["indices"], case["vertex_count"], case["layer_count"])
        except SpecError as e:
            if case.get("error"):
                print("ok  %s: refused (%s)" % (name, e))
                continue
            raise Mismatch("%s: the reference refuses the input (%s), the library accepts it" % (name, e))
        if case.get("error"):
            raise Mismatch("%s: the library refuses the input, the reference accepts it" % name)
        compare_result(name, ref, case["expected"], FULL_FIELDS)
        print("ok  %s: %d vertices, %d layers (%s)"
              % (name, case["vertex_count"], ref["layer_count"], " ".join(str(len(x)) for x in ref["vertices"])))
    return len(cases)


def main(argv):
    if len(argv) >= 2 and argv[1] == "cli":
        args = argv[2:]
        strata, settings, files = None, ["auto"], []
        i = 0
        while i < len(args):
            if args[i] == "--strata" and i + 1 < len(args):
                strata = args[i + 1]
                i += 2
            elif args[i] == "--layers" and i + 1 < len(args):
                settings = args[i + 1].split(",")
                i += 2
            else:
                files.append(args[i])
                i += 1
        if not strata or not files:
            print(__doc__, file=sys.stderr)
            return 2
        work = lambda: run_cli(strata, files, settings)
    elif len(argv) == 3 and argv[1] == "compare":
        work = lambda: run_cases(argv[2])
    elif len(argv) in (3, 5) and argv[1] == "dump":
        setting = argv[4] if len(argv) == 5 and argv[3] == "--layers" else "auto"
        for m, p, vertex_count, indices in read_glb_primitives(argv[2]):
            ref = decompose(indices, vertex_count, 0 if setting == "auto" else int(setting))
            ref.update({"mesh": m, "primitive": p})
            print(json.dumps(ref))
        return 0
    else:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        count = work()
    except Mismatch as e:
        print("MISMATCH " + str(e), file=sys.stderr)
        return 1
    except (OSError, ValueError, KeyError) as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    print("all %d decompositions match" % count)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
