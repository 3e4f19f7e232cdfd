#!/usr/bin/env python3
"""Regenerates results/README.md and the rate-distortion plots in results/ from measurements.

Usage: scripts/results.py [--strata build/bin/strata] [--data ../shared/data] [--quick]
                          [--only all|web|speed|peers|parity|seek|loader] [--baseline OTHER_STRATA]

Runs `strata bench --json` over a quantization sweep for each coder mode on the paper's
sequences (Chicken, Cow), interpolates bpvf at the paper's KG points (log-KG linear), and
measures single-thread encode/decode throughput, and compares whole files with gltfpack -cc.
Everything printed comes from this run.
"""
import argparse, json, math, os, platform, subprocess, sys, datetime

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# name, description, bench flags
MODES = [
    ("SRPC", "single resolution (1 layer, linear, I P P)", ["--layers", "1", "--order", "lopc", "--predictor", "linear"]),
    ("LOLPC", "layered, linear, I P P", ["--order", "lopc", "--predictor", "linear"]),
    ("LOPC", "layered, predictor choice, I P P", ["--order", "lopc", "--predictor", "auto"]),
    ("LBLPC", "layered, linear, bi-directional (paper sec. 4)", ["--order", "lbpc", "--predictor", "linear"]),
    ("LBPC", "layered, predictor choice, bi-directional", ["--order", "lbpc", "--predictor", "auto"]),
    ("HB-lin", "layered, linear, hierarchical B (GOP 16)", ["--order", "hier", "--gop", "16", "--predictor", "linear"]),
    ("HB", "layered, predictor choice, hierarchical B (GOP 16)", ["--order", "hier", "--gop", "16", "--predictor", "auto"]),
    ("HB-noRDO", "HB without RDO quantization", ["--order", "hier", "--gop", "16", "--predictor", "auto", "--rdo", "0"]),
    ("HB-auto", "HB with the automatic layer count (strata's default)", ["--layers", "auto", "--order", "hier", "--gop", "16", "--predictor", "auto"]),
]
SEQUENCES = [("chicken", 8, 0.02, 8.87, 7.1), ("cow", 6, 0.15, 6.62, 5.3)]
KG_POINTS = [0.02, 0.15]


DISCUSSION = """## Where our numbers differ from the paper, and why

(The percentages are in the per-sequence lists above, from this run.)

- **The non-linear predictor pays, a lot** (LOPC against LOLPC, LBPC against LBLPC: two to three
  times the paper's 13-15%), while the authors' own FAMC implementation measured its non-linear
  predictor *worse* than its linear one on every sequence (anchors.md). Our patch predictor builds
  the ring normal by Newell's method over the ordered ring (no eigen-solve, no sign ambiguity),
  fixes x by the first ring vertex, and falls back to linear per direction only where a frame is
  degenerate; the encoder also picks the predictor per layer and frame from exact entropy-coder
  costs, not from a squared-error proxy.
- **Layered linear is worse than single-resolution linear here** (LOLPC above SRPC by a few
  percent), where the paper has layered linear below SRPC. The coarse layers' rings span large
  triangles, and averaging their motion predicts a vertex worse than the few close,
  earlier-visited neighbours of the single-resolution traversal. The gains of layering come with
  the non-linear predictor (LOPC and LBPC against SRPC are well beyond the paper's figures).
- **Beyond the paper:** hierarchical B-frames (GOP 16), the automatic layer count (12 layers on
  these meshes), rate-distortion optimised quantization on a d/8 grid with coarser steps at the
  deepest B levels, and adaptive context modelling bring the best mode far below FAMC's layered
  coder (the "best mode" lines above). These rates are the stream alone; the self-contained glTF
  (connectivity in Draco, JSON) is measured by scripts/compare-gltfpack.py.
- **Entropy coder:** stream version 4 codes each residual as one symbol of a static 16-symbol table
  sent per chunk segment, with four interleaved rANS states (spec/bitstream-entropy.md), and a
  temporal context (the vertex's residual magnitude in its reference frames); its files are 1.3%
  (KG 0.02) and 2.8% (KG 0.15) smaller than version 3's adaptive models on these sequences
  (results/speed-experiments.md section 5).
""".splitlines()


def bench(strata, path, flags, bits, repeat=1):
    cmd = [strata, "bench", path, "--json", "--repeat", str(repeat), "-q", str(bits)] + flags
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[0])


def interpolate(points, kg):
    """bpvf at kg, linear in log(KG) between the two sweep points around it; None outside."""
    pts = sorted((p["kg"], p["bpvf"]) for p in points if p["kg"] > 0)
    for (k0, b0), (k1, b1) in zip(pts, pts[1:]):
        if k0 <= kg <= k1:
            t = math.log(kg / k0) / math.log(k1 / k0) if k1 > k0 else 0
            return b0 + t * (b1 - b0)
    return None


def svg_plot(title, curves, path, kg_marks):
    W, H, L, R, T, B = 640, 420, 60, 150, 30, 50
    xs = [p["kg"] for c in curves.values() for p in c]
    ys = [p["bpvf"] for c in curves.values() for p in c]
    x0, x1 = math.log10(min(xs)), math.log10(max(xs))
    y0, y1 = 0, max(ys) * 1.05
    X = lambda k: L + (math.log10(k) - x0) / (x1 - x0) * (W - L - R)
    Y = lambda b: H - B - (b - y0) / (y1 - y0) * (H - T - B)
    colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"]
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="11">',
         f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<text x="{L}" y="18" font-size="13">{title}</text>',
         f'<line x1="{L}" y1="{H-B}" x2="{W-R}" y2="{H-B}" stroke="black"/>',
         f'<line x1="{L}" y1="{T}" x2="{L}" y2="{H-B}" stroke="black"/>',
         f'<text x="{(L+W-R)/2}" y="{H-12}" text-anchor="middle">KG error (log scale)</text>',
         f'<text x="14" y="{(T+H-B)/2}" transform="rotate(-90 14 {(T+H-B)/2})" text-anchor="middle">bpvf</text>']
    for e in range(math.floor(x0), math.ceil(x1) + 1):
        for m in (1, 2, 5):
            k = m * 10 ** e
            if x0 <= math.log10(k) <= x1:
                s.append(f'<line x1="{X(k):.1f}" y1="{H-B}" x2="{X(k):.1f}" y2="{H-B+4}" stroke="black"/>')
                s.append(f'<text x="{X(k):.1f}" y="{H-B+16}" text-anchor="middle">{k:g}</text>')
    step = 2 if y1 > 12 else 1
    for b in range(0, int(y1) + 1, step):
        s.append(f'<line x1="{L-4}" y1="{Y(b):.1f}" x2="{W-R}" y2="{Y(b):.1f}" stroke="#eee"/>')
        s.append(f'<text x="{L-8}" y="{Y(b)+4:.1f}" text-anchor="end">{b}</text>')
    for k in kg_marks:
        if x0 <= math.log10(k) <= x1:
            s.append(f'<line x1="{X(k):.1f}" y1="{T}" x2="{X(k):.1f}" y2="{H-B}" stroke="#999" stroke-dasharray="4 3"/>')
    for i, (name, pts) in enumerate(curves.items()):
        pts = sorted(pts, key=lambda p: p["kg"])
        c = colors[i % len(colors)]
        d = " ".join(f'{X(p["kg"]):.1f},{Y(p["bpvf"]):.1f}' for p in pts)
        s.append(f'<polyline points="{d}" fill="none" stroke="{c}" stroke-width="1.6"/>')
        for p in pts:
            s.append(f'<circle cx="{X(p["kg"]):.1f}" cy="{Y(p["bpvf"]):.1f}" r="2.2" fill="{c}"/>')
        s.append(f'<line x1="{W-R+10}" y1="{T+10+i*16}" x2="{W-R+28}" y2="{T+10+i*16}" stroke="{c}" stroke-width="2"/>')
        s.append(f'<text x="{W-R+32}" y="{T+14+i*16}">{name}</text>')
    s.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(s) + "\n")


def web_results(build_dir, out_dir):
    """results/web.md: native vs WASM (node, Chromium) decode throughput on the same streams, as
    printed by the web tests (tests/web), which decode each stream natively and in WASM; and the
    plugin's streaming mode on a 60 M vertex-frame sequence (WebBrowser.StreamsALongSequence with
    STRATA_WEB_STREAM_FRAMES=3000; ctest runs it with 300 frames)."""
    test = os.path.join(build_dir, "tests", "test_web")
    lines = ["# strata in the browser: decode throughput", "",
             f"Regenerated by `scripts/results.py` (`--only web` for this page alone) on {datetime.date.today()} on {machine()},",
             f"load average {os.getloadavg()[0]:.1f}. Native and WASM decode the same stream to identical bytes (tests/web checks",
             "it); the rows are what the web tests print. WASM rows in Chromium are one cold decode including the",
             "layer decomposition; native and node rows are the best of 3, decomposition timed apart.", "",
             "| decoder and stream | measurement |", "|---|---|"]
    stream_lines = []
    if not os.path.exists(test):
        lines.append(f"| - | {test} not built (emscripten missing?) |")
    else:
        for flt in ["WebWasm.NodeDecodesTheSameBytesAsNative", "WebBrowser.ViewerDecodesPlaysAndRenders"]:
            r = subprocess.run([test, f"--gtest_filter={flt}"], capture_output=True, text=True)
            for line in r.stdout.splitlines():
                if "vertex-frames/s" in line and (line.startswith("native") or line.startswith("node") or line.startswith("chromium")):
                    where, _, rest = line.partition(":")
                    lines.append(f"| {where} | {rest.strip()} |")
        env = dict(os.environ, STRATA_WEB_STREAM_FRAMES="3000")
        r = subprocess.run([test, "--gtest_filter=WebBrowser.StreamsALongSequence"], capture_output=True, text=True, env=env)
        load = os.getloadavg()[0]
        for line in r.stdout.splitlines():
            if line.startswith("chromium streaming") or line.startswith("long sequence:") or line.startswith("     long.glb") \
                    or line.startswith("FAIL"):
                stream_lines.append(line.strip())
        stream_lines.append(f"(load average {load:.1f} when it finished; test {'passed' if r.returncode == 0 else 'FAILED'})")
    lines += ["", "## Streaming playback (the plugin's `streaming` mode)", "",
              "`WebBrowser.StreamsALongSequence` with `STRATA_WEB_STREAM_FRAMES=3000`: synth::torus(200, 100, 3000), 20,000",
              "vertices x 3000 frames = 60 M vertex-frames, `strata encode --keyframe 32`, opened by the viewer with its",
              "defaults (it streams from 4 M vertex-frames on) in headless Chromium with SwiftShader WebGL at 640x480.",
              "Frames reached through the mixer (seeking back and forth) equal `strata decode`'s bit for bit. Memory is",
              "`performance.measureUserAgentSpecificMemory()` (page and worker; the page is cross-origin isolated);",
              "\"decoded data held\" is the stream's frame slots and attributes. Seek latency: from the request to the",
              "frame on show, 12 cold seeks across the sequence. On a shared machine the frame rate is bounded by",
              "software rendering (renders/s) before decoding; the worker's decode time per frame is the decoder's share,",
              "and the \"without drawing\" line is the same playback with the render loop stopped and the mixer ticked",
              "at 60 Hz (the stream's own pace). The test asserts 30 frames/s only below a load average of one per core.", "",
              "```"] + stream_lines + ["```"]
    with open(os.path.join(out_dir, "web.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def machine():
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


SPEED_RUNS = [("chicken", 12, ["--order", "hier", "--predictor", "auto"]),
              ("chicken", 12, ["--order", "hier", "--predictor", "linear"]),
              ("cow", 9, ["--order", "hier", "--predictor", "auto"]),
              ("cow", 9, ["--order", "hier", "--predictor", "linear"]),
              ("dance", 11, ["--order", "hier", "--predictor", "auto"]),
              ("dance", 11, ["--order", "hier", "--predictor", "linear"])]
SPEED_REPEAT = 5
# The table is measured SPEED_ROUNDS times, one round over every run after the other, and each
# figure is the best over the rounds: on a virtual machine a slow spell lasts seconds (the thread's
# CPU time slows down with the wall clock, so it is not other processes) and would otherwise
# decide a whole row (one round measured cow -24% and a later one +43% on the same binary).
SPEED_ROUNDS = 3
SPEED_KEYS = ["encode_vertex_frames_per_second", "encode_cpu_vertex_frames_per_second",
              "decode_vertex_frames_per_second", "decode_cpu_vertex_frames_per_second"]


def speed_section(a):
    """The speed table: one thread, best of SPEED_ROUNDS x SPEED_REPEAT runs of `strata bench`."""
    lines = [f"## Speed (one thread, best of {SPEED_ROUNDS} rounds x {SPEED_REPEAT} runs)", "",
             f"Measured {datetime.date.today()} on {machine()}. Load average when the speed runs started: "
             f"{os.getloadavg()[0]:.1f} (on a shared machine, times are", "upper bounds of the true cost).", "",
             "Wall clock, and in brackets per CPU second of the benchmark thread (`strata bench` reports both; on a",
             "loaded machine the CPU-time figure is the closer one to an idle core).", "",
             "| sequence | mode | bpvf | KG | encode (M vertex-frames/s) | decode (M vertex-frames/s) | streamed decode memory |",
             "|---|---|---|---|---|---|---|"]
    best = {}
    for _ in range(SPEED_ROUNDS):
        for i, (name, q, flags) in enumerate(SPEED_RUNS):
            path = os.path.join(a.data, name + ".glb")
            if not os.path.exists(path):
                continue
            r = bench(a.strata, path, flags, q, repeat=SPEED_REPEAT)
            if i in best:
                for k in SPEED_KEYS:
                    r[k] = max(r[k], best[i][k])
            best[i] = r
    for i, (name, q, flags) in enumerate(SPEED_RUNS):
        if i not in best:
            continue
        r = best[i]
        lines.append(f"| {name} | {' '.join(flags)} -q {q} | {r['bpvf']:.2f} | {r['kg']:.4f} | "
                     f"{r['encode_vertex_frames_per_second'] / 1e6:.2f} ({r['encode_cpu_vertex_frames_per_second'] / 1e6:.2f}) | "
                     f"{r['decode_vertex_frames_per_second'] / 1e6:.2f} ({r['decode_cpu_vertex_frames_per_second'] / 1e6:.2f}) | "
                     f"{r['streamed_decode_peak_bytes'] / 1024:.0f} KiB |")
    lines.append("")
    lines += ["The last column is the decoder's own peak working memory for a streamed decode (frame slots,",
              "local-frame memos, models; one output frame buffer is the caller's): O(V), independent of F.", ""]
    lines += predictor_speed_lines(a)
    return lines


def predictor_speed_lines(a):
    """The layer predictors alone (bench/bench_predictors.cpp), best of 3 repetitions."""
    bench_bin = os.path.join(os.path.dirname(a.strata), "strata_bench")
    if not os.path.exists(bench_bin):
        return []
    out = subprocess.run([bench_bin, "--benchmark_filter=Predict", "--benchmark_repetitions=3", "--benchmark_format=json"],
                         capture_output=True, text=True).stdout
    try:
        best = {}
        for b in json.loads(out)["benchmarks"]:
            if b.get("run_type") != "iteration":
                continue
            name = b["run_name"]
            if name not in best or b["items_per_second"] > best[name]["items_per_second"]:
                best[name] = b
    except (ValueError, KeyError):
        return ["(predictor benchmark output could not be read)", ""]
    lines = ["### The layer predictors alone (`strata_bench --benchmark_filter=Predict`, best of 3)", "",
             "The prediction half of decoding a layer > 1, without entropy decoding: the finest layer of a subdivided",
             "icosphere (2,562 vertices), three frames on a 2^12 grid. Patch/cold also computes the reference",
             "frames' local frames; patch/warm only the current frame's (the usual case when decoding). /0: P frame,",
             "/1: B frame.", "",
             "| benchmark | M vertices/s | CPU time per layer |", "|---|---|---|"]
    for name, b in best.items():
        lines.append(f"| {name} | {b['items_per_second'] / 1e6:.2f} | {b['cpu_time']:.1f} {b['time_unit']} |")
    lines.append("")
    return lines


SEEK_SEQUENCES = ["chicken", "dance"]
SEEK_INTERVALS = [0, 16, 32, 48, 64, 96, 128]


def seek_results(a):
    """results/seek.md: random-access interval (--keyframe) against bytes and the worst cold seek."""
    lines = ["# Random access: key-frame interval against bytes and seek time", "",
             f"Regenerated by `scripts/results.py --only seek` on {datetime.date.today()} on {machine()}.", "",
             "`strata bench SEQ --error 0.15 --keyframe K --repeat 3` (default frame order: hierarchical B, group 16).",
             "A cold seek is a new decoder, `seek(k)`, one `next()`, to the frame whose seek decodes the most frames",
             "(the frame coded last in its segment); its CPU time is compared with decoding the whole sequence. The",
             "target of issue 16: at most 15% at default settings on chicken and dance. Stream bytes are the whole",
             "stream (all layers and the header), at the step the KG search chose for that K.", "",
             "| sequence | key-frame interval | stream bytes | vs one segment | bpvf | KG | frames a worst seek decodes | worst cold seek | of a whole decode |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name in SEEK_SEQUENCES:
        path = os.path.join(a.data, name + ".glb")
        if not os.path.exists(path):
            lines.append(f"| {name} | ({name}.glb not found in {a.data}) | | | | | | | |")
            continue
        base = None
        for k in SEEK_INTERVALS:
            cmd = [a.strata, "bench", path, "--json", "--repeat", "3", "--error", "0.15", "--keyframe", str(k)]
            r = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().splitlines()[0])
            if k and k >= r["frames"]:
                continue
            base = base or r["stream_bytes"]
            print(f"seek {name} K={k}: {r['stream_bytes']} B, seek {r['seek_worst_fraction_of_decode']:.3f}", file=sys.stderr)
            lines.append(f"| {name} | {k or 'none (one segment)'} | {r['stream_bytes']:,} | "
                         f"{100 * (r['stream_bytes'] / base - 1):+.1f}% | {r['bpvf']:.3f} | {r['kg']:.4f} | "
                         f"{r['seek_worst_decoded_frames']} of {r['frames']} | {1e3 * r['seek_worst_cpu_seconds']:.1f} ms | "
                         f"{100 * r['seek_worst_fraction_of_decode']:.1f}% |")
    lines.append("")
    with open(os.path.join(a.out, "seek.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    return os.path.join(a.out, "seek.md")


# The morph-animated files of issue 15's "never larger than gltfpack" (under --data).
PARITY_FILES = ["gltf-samples/AnimatedMorphCube/AnimatedMorphCube.gltf",
                "gltf-samples/AnimatedMorphSphere/AnimatedMorphSphere.gltf",
                "gltf-samples/MorphStressTest/MorphStressTest.gltf",
                "gltf-samples/MorphPrimitivesTest/MorphPrimitivesTest.gltf",
                "gltf-samples/SimpleMorph/SimpleMorph.gltf",
                "gltf-samples/RobotExpressive/RobotExpressive.glb",
                "gltf-samples/Horse/Horse.glb",
                "chicken.glb", "cow.glb", "dance.glb", "horse-gallop.glb"]


def parity_section(a):
    """Default `strata encode` against `gltfpack -cc` per file, with where each file's bytes go."""
    import tempfile
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    from gltf_bytes import breakdown
    tmp = tempfile.mkdtemp(prefix="strata-parity-")
    lines = ["## Against gltfpack -cc (default settings, whole files)", "",
             "Issue 15: at default settings `strata encode` must be at most gltfpack -cc's size plus 5% and 1 KB. "
             "Bytes of the",
             "whole .glb each tool writes from the same input" +
             (f"; *before* is `{a.baseline}`." if a.baseline else ".") + " The breakdown "
             "(`scripts/gltf_bytes.py`) puts each bufferView",
             "in the category of its first user; gltfpack keeps morph targets in the vertex attributes' bufferViews.", "",
             "| file | strata | gltfpack -cc | strata / gltfpack | bound (x1.05 + 1 KB) |" + (" before |" if a.baseline else ""),
             "|---|---|---|---|---|" + ("---|" if a.baseline else "")]
    details = []
    def short(b):
        parts = [f"JSON {b['json']}"] + [f"{k} {v}" for k, v in b["parts"].items() if v]
        return ", ".join(parts)
    for f in PARITY_FILES:
        src = os.path.join(a.data, f)
        if not os.path.exists(src):
            continue
        stem = os.path.splitext(os.path.basename(f))[0]
        ours, theirs, before = (os.path.join(tmp, stem + x) for x in (".strata.glb", ".gltfpack.glb", ".before.glb"))
        subprocess.run([a.strata, "encode", src, "-o", ours], check=True, capture_output=True)
        subprocess.run(["gltfpack", "-i", src, "-o", theirs, "-cc"], check=True, capture_output=True)
        if a.baseline:
            subprocess.run([a.baseline, "encode", src, "-o", before], check=True, capture_output=True)
        o, t = os.path.getsize(ours), os.path.getsize(theirs)
        limit = t * 1.05 + 1024
        row = f"| {stem} | {o:,} | {t:,} | {o / t:.2f} | {'within' if o <= limit else 'OVER'} |"
        if a.baseline:
            row += f" {os.path.getsize(before):,} |"
        lines.append(row)
        details.append(f"- **{stem}** strata: {short(breakdown(ours))}; gltfpack: {short(breakdown(theirs))}" +
                       (f"; before: {short(breakdown(before))}" if a.baseline else ""))
    lines += ["", "Where the bytes go (bytes per category):", ""] + details + [""]
    return lines


def replace_section(readme, heading, lines, before="## Layer decomposition"):
    """Splices a new section (from its "## heading" to the next "## ") into an existing results page
    (for --only speed / peers); a page without it gets it before the `before` section (or at the end)."""
    text = open(readme).read()
    begin = text.find("## " + heading)
    if begin < 0:
        begin = text.find(before)
        begin = len(text) if begin < 0 else begin
        end = begin
    else:
        end = text.find("\n## ", begin)
        end = len(text) if end < 0 else end + 1
    with open(readme, "w") as f:
        f.write(text[:begin] + "\n".join(lines) + "\n" + text[end:])


PEER_SEQUENCES = ["chicken", "cow", "dance", "horse-gallop"]
PEER_KGS = ["0.15", "0.02"]
PEER_CODERS = [("draco_keyframe", "Draco keyframe animation"), ("draco_mesh", "Draco mesh per frame"),
               ("meshopt", "meshopt (gltfpack -cc)")]
PEER_ROUNDS = 3


def peers_section(a):
    """strata beside Draco (keyframe coder, mesh coder per frame) and meshopt: bench/peers/bench_peers.cpp,
    every row the best of PEER_ROUNDS interleaved repetitions."""
    lines = [f"## Peers: strata beside Draco and meshopt (one thread, best of {PEER_ROUNDS} interleaved rounds)", ""]
    bench_bin = os.path.join(os.path.dirname(a.strata), "strata_peers_bench")
    present = [n for n in PEER_SEQUENCES if os.path.exists(os.path.join(a.data, n + ".glb"))]
    if not os.path.exists(bench_bin):
        return lines + [f"({bench_bin} not built: peers table skipped)", ""]
    if not present:
        return lines + [f"(none of {', '.join(n + '.glb' for n in PEER_SEQUENCES)} in {a.data}: peers table skipped)", ""]
    load = os.getloadavg()[0]
    r = subprocess.run([bench_bin, f"--data={a.data}", f"--benchmark_repetitions={PEER_ROUNDS}",
                        "--benchmark_enable_random_interleaving=true", "--benchmark_format=json"],
                       capture_output=True, text=True)
    try:
        rows = json.loads(r.stdout)["benchmarks"]
    except ValueError:
        return lines + ["(strata_peers_bench output could not be read: " + r.stderr.strip().splitlines()[-1:][0] + ")", ""]
    best = {}
    for b in rows:
        if b.get("run_type") != "iteration":
            continue
        name = b["run_name"]
        if name not in best or b["items_per_second"] > best[name]["items_per_second"]:
            best[name] = b
    lines += [f"Measured {datetime.date.today()} on {machine()}; load average {load:.1f} when it started. One run of",
              "`build/bin/strata_peers_bench` (`scripts/results.py --only peers` regenerates this section alone):",
              "on each sequence and target KG, strata encodes as `strata bench IN --error KG` does, and its",
              "measured max error is the bound each peer is matched to: the peer's coarsest quantization whose own",
              "decode stays within it (Draco: bits per keyframe attribute / per frame; meshopt: gltfpack's -vp).",
              "Speeds are M vertex-frames per CPU second of the one thread, encode and decode of the whole sequence",
              "to float positions, the best of interleaved Google Benchmark repetitions; strata's decode, like",
              "`strata bench`'s, does not count the layer decomposition (see its speed below).", "",
              "- strata bpvf: the whole file `strata encode --error KG` writes (connectivity, normals and the",
              "  weights animation included) / the stream alone (positions only).",
              "- Draco keyframe: one point per frame, the positions in keyframe attributes of 85 vertices (255",
              "  components, Draco's most) each. Positions only. Both Draco coders run at draco_encoder's default",
              "  compression level 7 (speed 3).",
              "- Draco mesh per frame: each frame's mesh with edgebreaker and POSITION quantized for the bound, as",
              "  one KHR_draco_mesh_compression primitive per frame would carry it (its connectivity every frame).",
              "- meshopt: what gltfpack 0.18 -cc writes for the morph targets, reproduced with libmeshoptimizer 0.18:",
              "  its vertex order, frame 0 as the base on a uint16 grid, the other frames as int8/int16 deltas, the",
              "  streams of one stride in one bufferView, each bufferView one meshopt_encodeVertexBuffer (gltfpack",
              "  filters no position stream; on chicken at -vp 15 this writes 3,302,170 bytes, gltfpack's own file",
              "  3,300,464). Decoded with meshopt_decodeVertexBuffer plus the dequantization (glTF node scale and",
              "  offset). Positions only; \"bound not reached\": even -vp 16, gltfpack's finest, is coarser.", "",
              "| sequence | KG target | coder | quantization | bpvf | KG | max error | encode M vf/s | decode M vf/s |",
              "|---|---|---|---|---|---|---|---|---|"]
    ratios = ["", "Ratios strata / peer at the same max error (bytes: strata's whole file; below 1 strata is smaller;",
              "speed: above 1 strata is faster):", "",
              "| sequence | KG target | peer | bytes | encode speed | decode speed |", "|---|---|---|---|---|---|"]
    mvfs = lambda b: b["items_per_second"] / 1e6
    for seq in present:
        for kg in PEER_KGS:
            key = f"{seq}/kg{kg}/"
            se, sd = best.get(key + "strata/encode"), best.get(key + "strata/decode")
            if not se or not sd:
                continue
            lines.append(f"| {seq} | {kg} | strata | step {sd['step']:.4g}, {sd['layers']:.0f} layers | "
                         f"{sd['file_bpvf']:.2f} / {sd['bpvf']:.2f} | {sd['kg']:.4f} | {sd['max_abs']:.4g} | "
                         f"{mvfs(se):.2f} | {mvfs(sd):.2f} |")
            for coder, label in PEER_CODERS:
                pe, pd = best.get(key + coder + "/encode"), best.get(key + coder + "/decode")
                if not pe or not pd:
                    continue
                unmatched = "" if pd["matched"] else " (bound not reached)"
                lines.append(f"| {seq} | {kg} | {label} | {pd.get('label', '')}{unmatched} | {pd['bpvf']:.2f} | "
                             f"{pd['kg']:.4f} | {pd['max_abs']:.4g} | {mvfs(pe):.2f} | {mvfs(pd):.2f} |")
                ratios.append(f"| {seq} | {kg} | {label}{unmatched} | {sd['file_bpvf'] / pd['bpvf']:.3f} | "
                              f"{mvfs(se) / mvfs(pe):.2f} | {mvfs(sd) / mvfs(pd):.2f} |")
    missing = [n for n in PEER_SEQUENCES if n not in present]
    if missing:
        lines += ["", f"({', '.join(n + '.glb' for n in missing)} not in {a.data}: skipped)"]
    return lines + ratios + [""]


LOADER_ROUNDS = 5


def loader_section(a):
    """What the loader costs an engine: opening dance (bench/loader/bench_open.cpp, beside the
    --baseline build's when given) and how many 10k-vertex streams one core plays at 30 fps
    (bench/loader/bench_streams.cpp)."""
    import tempfile
    bindir = os.path.dirname(a.strata)
    lines = ["## Loader: opening a file, and streams per core", ""]
    open_bench, streams_bench = (os.path.join(bindir, n) for n in ("strata_open_bench", "strata_streams_bench"))
    if not os.path.exists(open_bench) or not os.path.exists(streams_bench):
        return lines + [f"(strata_open_bench or strata_streams_bench not built in {bindir}: section skipped)", ""]
    tmp = tempfile.mkdtemp(prefix="strata-loader-")
    lines += [f"Measured {datetime.date.today()} on {machine()} (`scripts/results.py --only loader` regenerates this",
              "section alone).", ""]
    dance = os.path.join(a.data, "dance.glb")
    if os.path.exists(dance):
        coded = os.path.join(tmp, "dance.glb")
        subprocess.run([a.strata, "encode", dance, "-o", coded], check=True, capture_output=True)
        builds = [("this build", open_bench)]
        if a.baseline and os.path.exists(os.path.join(os.path.dirname(a.baseline), "strata_open_bench")):
            builds.insert(0, (f"before (`{a.baseline}`)", os.path.join(os.path.dirname(a.baseline), "strata_open_bench")))
        # Wall times on a shared machine: LOADER_ROUNDS interleaved runs of each build, the best of each.
        rows = []
        for _ in range(LOADER_ROUNDS):
            for i, (label, b) in enumerate(builds):
                r = json.loads(subprocess.run([b, coded, "20"], check=True, capture_output=True, text=True).stdout)
                if len(rows) <= i:
                    rows.append((label, r))
                for key in ("open_seconds", "first_use_seconds"):
                    rows[i][1][key] = min(rows[i][1][key], r[key])
        r0 = rows[0][1]
        mb = lambda b: f"{b / 1e6:.2f} MB"
        lines += [f"Opening dance ({r0['vertices']:,} vertices, {r0['frames']} frames; `strata encode` defaults: "
                  f"{r0['file_bytes']:,} bytes) from memory with `File::open` (`build/bin/strata_open_bench FILE 20`):",
                  f"the best wall time of {LOADER_ROUNDS} x 20 opens (rounds interleaved between the builds), and the heap the",
                  "open takes at its peak and still holds when it returns",
                  "(every C++ allocation, counted by the bench's operator new; the caller's copy of the file not counted).",
                  "First use: `decode_static` and the first frame of a new FrameDecoder. One index fetch: a",
                  "`strata_decode_indices` call into the caller's array.", "",
                  "| loader | open | open: heap peak | open: heap held | first use | first use: heap peak | one index fetch: heap |",
                  "|---|---|---|---|---|---|---|"]
        for label, r in rows:
            lines.append(f"| {label} | {1e3 * r['open_seconds']:.1f} ms | {mb(r['open_peak_bytes'])} | "
                         f"{mb(r['open_held_bytes'])} | {1e3 * r['first_use_seconds']:.1f} ms | "
                         f"{mb(r['first_use_peak_bytes'])} | {r['indices_call_peak_bytes']:,} B |")
        lines.append("")
    else:
        lines += [f"(dance.glb not in {a.data}: the open measurement skipped)", ""]
    out = subprocess.run([streams_bench, tmp, "2"], check=True, capture_output=True, text=True).stdout
    rows = [json.loads(l) for l in out.splitlines() if l.strip()]
    runs = [r for r in rows if not r.get("summary")]
    summary = [r for r in rows if r.get("summary")][0]
    lines += [f"Streams per core (`build/bin/strata_streams_bench DIR 2`): a {runs[0]['vertices']:,}-vertex, "
              f"{runs[0]['frames']}-frame animation (`synth::torus(100, 100, 300)`, `strata encode` defaults, "
              f"{runs[0]['file_bytes']:,} bytes); N FrameDecoders, one per stream, started at different frames and",
              "stepped round-robin, one frame each per round, into interleaved 32-byte-per-vertex buffers, looping at",
              "the end; at least 2 CPU seconds of this one thread per N. Sustained streams = vertex-frames per CPU",
              "second / (30 fps x 10,000 vertices).", "",
              "| streams decoded at once | M vertex-frames / CPU s | 10k-vertex 30 fps streams one core sustains |",
              "|---|---|---|"]
    for r in runs:
        lines.append(f"| {r['streams_decoded']} | {r['vertex_frames_per_second'] / 1e6:.2f} | {r['sustainable_streams']:.1f} |")
    lines += ["", f"One core sustains **{summary['sustainable_streams']:.0f}** such streams (the slowest row: "
              f"{summary['vertex_frames_per_second'] / 1e6:.2f} M vertex-frames per second).", ""]
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--strata", default=os.path.join(ROOT, "build", "bin", "strata"))
    ap.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data"))
    ap.add_argument("--out", default=os.path.join(ROOT, "results"))
    ap.add_argument("--quick", action="store_true", help="fewer sweep points (for a smoke run)")
    ap.add_argument("--only", choices=["all", "web", "speed", "peers", "parity", "seek", "loader"], default="all",
                    help="web: regenerate only results/web.md (the WASM throughput); speed: re-measure only the "
                         "speed table of results/README.md; peers: only its table of strata beside Draco and meshopt; "
                         "parity: only the gltfpack table; seek: only results/seek.md (random access); loader: only "
                         "its section of opening a file and streams per core")
    ap.add_argument("--baseline", help="another strata binary whose sizes the gltfpack table shows as 'before' (and "
                                       "whose build's strata_open_bench the loader section shows as 'before')")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    if a.only in ("speed", "peers", "parity", "loader"):
        readme = os.path.join(a.out, "README.md")
        if a.only == "speed":
            replace_section(readme, "Speed (", speed_section(a))
        elif a.only == "peers":
            replace_section(readme, "Peers: ", peers_section(a))
        elif a.only == "loader":
            replace_section(readme, "Loader: ", loader_section(a))
        else:
            replace_section(readme, "Against gltfpack -cc", parity_section(a))
        print(readme)
        return
    if a.only == "seek":
        print(seek_results(a))
        return
    web_results(os.path.dirname(os.path.dirname(a.strata)), a.out)
    if a.only == "web":
        print(os.path.join(a.out, "web.md"))
        return
    lines = ["# strata results", "",
             f"Regenerated by `scripts/results.py` on {datetime.date.today()} on {machine()}.", "",
             "Rate is bits per vertex per frame (bpvf) of the whole stream: every frame, frame 0 included, every",
             "layer, the header. Connectivity is not in it (it travels in Draco in the glTF container, see",
             "issue 5's page). KG is the Karni-Gotsman error of algorithm-notes.md (per-frame, per-axis",
             "centroid of the original). bpvf at a KG point is interpolated linearly in log(KG) between the",
             "two sweep points around it. Every mode uses RDO quantization unless named noRDO.", ""]
    summary = {}
    for name, layers, kg_target, famc, target in SEQUENCES:
        path = os.path.join(a.data, name + ".glb")
        if not os.path.exists(path):
            lines += [f"({name}.glb not found in {a.data}: skipped)", ""]
            continue
        bits_range = range(9, 16) if name == "chicken" else range(7, 14)  # cow needs q13 to reach KG 0.02
        if a.quick:
            bits_range = list(bits_range)[::2]
        curves = {}
        for mode, desc, flags in MODES:
            lf = [] if "--layers" in flags else ["--layers", str(layers)]
            pts = []
            for bits in bits_range:
                r = bench(a.strata, path, flags + lf, bits)
                pts.append(r)
                print(f"{name} {mode} q{bits}: {r['bpvf']:.3f} bpvf KG {r['kg']:.4f}", file=sys.stderr)
            curves[mode] = pts
        svg_plot(f"{name}: rate-distortion ({layers} layers)", curves, os.path.join(a.out, f"rd-{name}.svg"), KG_POINTS)
        lines += [f"## {name} ({layers} layers)", "", f"![rate-distortion]({'rd-' + name + '.svg'})", "",
                  "| mode | what | bpvf at KG 0.02 | bpvf at KG 0.15 |", "|---|---|---|---|"]
        at = {}
        for mode, desc, _ in MODES:
            vals = [interpolate(curves[mode], k) for k in KG_POINTS]
            at[mode] = vals
            fmt = lambda v: "out of sweep" if v is None else f"{v:.2f}"
            lines.append(f"| {mode} | {desc} | {fmt(vals[0])} | {fmt(vals[1])} |")
        ki = KG_POINTS.index(kg_target)
        best = min((v[ki], m) for m, v in at.items() if v[ki] is not None)
        summary[name] = (best, famc, target)
        def gain(a_, b_):
            return "n/a" if at[a_][ki] is None or at[b_][ki] is None else f"{100 * (1 - at[a_][ki] / at[b_][ki]):.1f}%"
        lines += ["", f"At KG {kg_target} (the paper's visually lossless point for {name}):", "",
                  f"- LOPC vs LOLPC: {gain('LOPC', 'LOLPC')} smaller (paper: about 13%)",
                  f"- LBPC vs LBLPC: {gain('LBPC', 'LBLPC')} smaller (paper: about 15%)",
                  f"- LBPC vs SRPC: {gain('LBPC', 'SRPC')} smaller (paper: {'17%' if name == 'chicken' else '19%'})",
                  f"- LOPC vs SRPC: {gain('LOPC', 'SRPC')} smaller (paper: {'5.5%' if name == 'chicken' else '14%'})",
                  f"- RDO quantization: HB vs HB-noRDO {gain('HB', 'HB-noRDO')} smaller",
                  f"- best mode {best[1]}: {best[0]:.2f} bpvf; MPEG-4 FAMC layered (best, linear, B=15): {famc} bpvf "
                  f"(self-contained); target: at most {target}", ""]
        # Speed, one thread, best of 3, at the mode and step nearest the target point.
        bits_at = min(curves["HB"], key=lambda p: abs(math.log(p["kg"] / kg_target)))
        lines += [f"Speed of HB near KG {kg_target} (KG {bits_at['kg']:.4f}, {bits_at['bpvf']:.2f} bpvf): "
                  f"see the speed table below.", ""]
    lines += speed_section(a)
    lines += peers_section(a)
    lines += parity_section(a)
    lines += loader_section(a)
    # Layer decomposition speed (Google Benchmark).
    bench_bin = os.path.join(os.path.dirname(a.strata), "strata_bench")
    if os.path.exists(bench_bin):
        out = subprocess.run([bench_bin, "--benchmark_filter=Decompose", "--benchmark_format=json"],
                             capture_output=True, text=True).stdout
        try:
            rows = json.loads(out)["benchmarks"]
            lines += ["## Layer decomposition speed (Google Benchmark, `strata_bench --benchmark_filter=Decompose`)", "",
                      "| benchmark | vertices/s | CPU time per run |", "|---|---|---|"]
            for b in rows:
                lines.append(f"| {b['name']} | {b.get('items_per_second', 0) / 1e6:.2f} M | {b['cpu_time']:.1f} {b['time_unit']} |")
            lines.append("")
        except (ValueError, KeyError):
            lines += ["(decomposition benchmark output could not be read)", ""]
    lines += DISCUSSION
    seek_results(a)
    lines += ["", "WebAssembly decoder throughput against the native decoder: [web.md](web.md).",
              "", "Random access (key-frame interval against bytes and cold-seek time): [seek.md](seek.md).",
              "", "Welded split vertices (`scripts/welding.py`): [welding.md](welding.md); authored normals and tangents "
              "(`scripts/normals-results.py`): [normals.md](normals.md).",
              "", "Speed experiments, landed and not, and what the targets would take: [speed-experiments.md](speed-experiments.md)."]
    with open(os.path.join(a.out, "README.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(os.path.join(a.out, "README.md"))


if __name__ == "__main__":
    main()
