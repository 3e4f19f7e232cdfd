// Helpers shared by the container tests: a test document with per-vertex texture coordinates,
// and the check that decoding a damaged document is refused with a clear error.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/error.h"
#include "container/container.h"
#include "gltf/gltf.h"

namespace strata::test {

// A document of the sequence with a TEXCOORD_0 that differs per vertex (so an order mix-up shows).
inline gltf::Document with_texcoords(const MeshSequence& s, std::vector<float>* uv) {
  gltf::Document doc = gltf::make_sequence_document(s);
  doc.name = "seq.glb";
  uv->resize(size_t(s.vertex_count) * 2);
  for (uint32_t v = 0; v < s.vertex_count; ++v) {
    (*uv)[v * 2] = float(v % 37) / 37.0f;
    (*uv)[v * 2 + 1] = float(v / 37) / float(s.vertex_count / 37 + 1);
  }
  int acc = gltf::add_float_accessor(doc, uv->data(), s.vertex_count, "VEC2", false, 34962);
  doc.json["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = acc;
  return doc;
}

// decode_document refuses the document with an Error whose message contains `fragment`.
inline void expect_decode_refused(const gltf::Document& doc, const std::string& fragment) {
  try {
    container::decode_document(doc);
    ADD_FAILURE() << "accepted; expected an error containing '" << fragment << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace strata::test
