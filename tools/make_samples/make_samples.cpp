// make_samples: writes the small procedural animations of samples/ (see samples/README.md).
//
//   make_samples DIR      writes DIR/closed-deform.glb, cloth.glb, components.glb, uv-seam.glb
//
// The output is deterministic (synth uses no libm transcendentals), so regenerating gives the same
// bytes; tests/io checks the committed files against the generators.
#include <filesystem>
#include <iostream>

#include "gltf/document.h"
#include "gltf/sequence.h"
#include "synth/synth.h"

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cerr << "usage: make_samples DIR\n"
                 "writes closed-deform.glb, cloth.glb, components.glb and uv-seam.glb into DIR\n";
    return argc == 2 ? 0 : 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    struct Sample {
      const char* file;
      strata::MeshSequence sequence;
    };
    // Keep in sync with samples/README.md and tests/io/samples_test.cpp.
    const Sample samples[] = {
        {"closed-deform.glb", strata::synth::closed_surface(3, 30)},
        {"cloth.glb", strata::synth::cloth_sheet(16, 60)},
        {"components.glb", strata::synth::components(2, 40, true)},
        {"uv-seam.glb", strata::synth::uv_seam_cylinder(24, 13, 60)},
    };
    for (const Sample& s : samples) {
      const std::string path = (dir / s.file).string();
      strata::gltf::write_document(strata::gltf::make_sequence_document(s.sequence), path);
      std::cout << path << ": " << s.sequence.vertex_count << " vertices, " << s.sequence.triangle_count()
                << " triangles, " << s.sequence.frame_count() << " frames, "
                << std::filesystem::file_size(path) << " bytes\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "make_samples: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
