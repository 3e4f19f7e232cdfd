// strata_streams_bench [SCRATCH_DIR] [SECONDS]: how many 10k-vertex, 30 fps animation streams one
// core plays. A 10,000-vertex, 300-frame animation (synth::torus(100, 100, 300)) is compressed with
// strata encode's defaults; N FrameDecoders over it (every stream its own decoder, starting a
// tenth of the sequence apart) are stepped round-robin, one frame each per round, into their own
// interleaved 32-byte-per-vertex buffers, looping at the end (seek(0)), for at least SECONDS of
// CPU time per N. The decode rate (vertex-frames per CPU second of this one thread) over 30 * 10k
// is the number of such streams the core sustains. Prints one JSON object per N, then a summary.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "container/container.h"
#include "gltf/gltf.h"
#include "strata/strata.h"
#include "synth/synth.h"

namespace {

constexpr double kFps = 30;
constexpr size_t kVertexBytes = 32;  // position at offset 0, the rest of the vertex left to the engine

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

[[noreturn]] void fail(const std::string& what, const strata::Status& s) {
  std::fprintf(stderr, "strata_streams_bench: %s: %s\n", what.c_str(), s.message.c_str());
  std::exit(1);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const double seconds = argc > 2 ? std::atof(argv[2]) : 2.0;
  const std::string path = dir + "/streams-10k.glb";
  strata::gltf::Document doc = strata::gltf::make_sequence_document(strata::synth::torus(100, 100, 300));
  doc.name = "streams-10k.glb";
  strata::gltf::write_document(strata::container::encode_document(doc, {}).document, path,
                               strata::container::write_options());
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  strata::File file;
  strata::Status s = strata::File::open(bytes.data(), bytes.size(), strata::BufferLoader(), &file);
  if (!s) fail("open", s);
  const strata::PrimitiveInfo& info = file.primitive(0);
  const double vertices = info.vertex_count;
  double best_rate = 0;
  for (int n : {1, 8, 24}) {
    std::vector<strata::FrameDecoder> decoders(static_cast<size_t>(n));
    std::vector<std::vector<uint8_t>> buffers(static_cast<size_t>(n), std::vector<uint8_t>(info.vertex_count * kVertexBytes));
    for (int i = 0; i < n; ++i)
      if (!(s = decoders[size_t(i)].open(file, 0)) || !(s = decoders[size_t(i)].seek(uint32_t(i % 10) * info.frame_count / 10)))
        fail("decoder", s);
    // A round steps every stream by one frame, looping at the end.
    auto round = [&] {
      for (int i = 0; i < n; ++i) {
        strata::FrameDecoder& d = decoders[size_t(i)];
        float* out = reinterpret_cast<float*>(buffers[size_t(i)].data());
        uint32_t frame = 0;
        bool done = false;
        if (!(s = d.next(out, &frame, &done, kVertexBytes))) fail("next", s);
        if (done && (!(s = d.seek(0)) || !(s = d.next(out, &frame, &done, kVertexBytes)))) fail("loop", s);
      }
    };
    round();  // not timed: it pays for the seeks above (a forward seek decodes what it skips on next())
    double frames = 0, elapsed = 0;
    const double t0 = thread_cpu_seconds();
    do {
      round();
      frames += n;
      elapsed = thread_cpu_seconds() - t0;
    } while (elapsed < seconds);
    const double rate = frames * vertices / elapsed;
    best_rate = n == 1 ? rate : std::min(best_rate, rate);  // the summary takes the slowest N
    std::printf("{\"streams_decoded\": %d, \"vertices\": %u, \"frames\": %u, \"file_bytes\": %zu, \"cpu_seconds\": %.3f, "
                "\"vertex_frames_per_second\": %.0f, \"sustainable_streams\": %.1f}\n",
                n, info.vertex_count, info.frame_count, bytes.size(), elapsed, rate, rate / (kFps * vertices));
  }
  std::printf("{\"summary\": true, \"vertex_frames_per_second\": %.0f, \"sustainable_streams\": %.1f}\n", best_rate,
              best_rate / (kFps * vertices));
  return 0;
}
