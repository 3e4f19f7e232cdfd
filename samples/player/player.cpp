// player FILE.glb: the loader in the shape of an engine loop (public API only, strata/strata.h).
//
// Open the file, upload the static mesh once, then every tick take the animation time t from a
// timeline, decode the frame shown at t straight into an interleaved vertex buffer, and "draw".
// Playing on, the decoder gives the next frame for the cost of one; when t jumps (a scrub back,
// a cut forward) it seeks first. Prints each tick's frame and decode time.
#include <strata/strata.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

namespace {

struct Vertex {  // what the engine's vertex shader reads: position, then its own attributes
  float position[3];
  float normal[3];
  float uv[2];
};

// The frame shown at time t: the last one whose presentation time is at most t.
uint32_t frame_at(const std::vector<float>& times, double t) {
  auto after = std::upper_bound(times.begin(), times.end(), float(t));
  return after == times.begin() ? 0 : uint32_t(after - times.begin() - 1);
}

int fail(const strata::Status& s) {
  std::fprintf(stderr, "player: %s\n", s.message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: player FILE.glb\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  strata::File file;
  strata::Status s = strata::File::open(bytes.data(), bytes.size(), strata::BufferLoader(), &file);
  if (!s) return fail(s);
  if (file.primitive_count() == 0) return fail(strata::Status::failure("no compressed primitive", strata::ErrorCode::invalid_argument));
  const strata::PrimitiveInfo& info = file.primitive(0);

  // Load time: the index buffer (and the static attributes) go to the GPU once.
  strata::StaticMesh mesh;
  if (!(s = file.decode_static(0, 0, &mesh))) return fail(s);
  std::vector<Vertex> vertex_buffer(mesh.vertex_count);
  strata::FrameDecoder decoder;
  if (!(s = decoder.open(file, 0))) return fail(s);

  // The timeline: play a second at 30 ticks per second, scrub back to 0.2 s, play on, cut
  // forward to 80% of the clip and play to its end.
  const double tick = 1.0 / 30, length = info.times.back();
  std::vector<double> timeline;
  for (double t = 0; t < 1.0 && t <= length; t += tick) timeline.push_back(t);
  for (double t = 0.2; t < 0.5 && t <= length; t += tick) timeline.push_back(t);
  for (double t = 0.8 * length; t <= length; t += tick) timeline.push_back(t);

  std::printf("%s: %u vertices, %u frames, %u layers\n", argv[1], info.vertex_count, info.frame_count, info.layer_count);
  uint32_t expected = 0;  // the frame the decoder gives next without a seek
  double total_ms = 0;
  int seeks = 0;
  for (double t : timeline) {
    const uint32_t want = frame_at(info.times, t);
    const auto t0 = std::chrono::steady_clock::now();
    const bool jump = want != expected;
    if (jump && !(s = decoder.seek(want))) return fail(s);
    uint32_t frame = 0;
    bool done = false;
    if (!(s = decoder.next(vertex_buffer[0].position, &frame, &done, sizeof(Vertex)))) return fail(s);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (done || frame != want) return fail(strata::Status::failure("the decoder gave another frame", strata::ErrorCode::corrupt));
    expected = frame + 1;
    total_ms += ms;
    seeks += jump ? 1 : 0;
    std::printf("t %6.3f s  frame %4u  %s %7.3f ms\n", t, frame, jump ? "seek+decode" : "decode     ", ms);
    // draw(vertex_buffer, mesh.indices) would go here.
  }
  std::printf("%zu ticks (%d seeks): %.3f ms decode per tick on average\n", timeline.size(), seeks,
              total_ms / double(timeline.size()));
  return 0;
}
