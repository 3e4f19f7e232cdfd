// EXT_meshopt_compression input: each compressed bufferView is decoded with meshoptimizer into
// the bytes its (fallback) buffer would hold, after which the document is plain glTF. (Output,
// the writer's side, is meshopt_encode.cpp: not in the decoder library.)
#include <meshoptimizer.h>

#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/internal.h"
#include "gltf/json_util.h"

namespace strata::gltf::detail {

void decode_meshopt(Document& doc) {
  const char* kName = "EXT_meshopt_compression";
  json& root = doc.json;
  size_t n = array_size(root, "bufferViews", doc.name);
  bool any = false;
  for (size_t i = 0; i < n; ++i) {
    json& view = root["bufferViews"][i];
    const json* exts = member(view, "extensions");
    const json* ext = exts ? member(*exts, kName) : nullptr;
    if (!ext) continue;
    any = true;
    std::string where = doc.name + ": " + at("bufferViews", i) + ".extensions." + kName;
    size_t source = get_index(*ext, "buffer", doc.buffers.size(), where);
    uint64_t offset = get_uint(*ext, "byteOffset", 0, where);
    uint64_t length = get_uint(*ext, "byteLength", -1, where);
    uint64_t stride = get_uint(*ext, "byteStride", -1, where);
    uint64_t count = get_uint(*ext, "count", -1, where);
    const json* mode = member(*ext, "mode");
    require(mode && mode->is_string(), where + ".mode: missing");
    std::string filter = "NONE";
    if (const json* f = member(*ext, "filter")) {
      require(f->is_string(), where + ".filter: must be a string");
      filter = f->get<std::string>();
    }
    const std::vector<uint8_t>& src = doc.buffers[source];
    require(offset <= src.size() && length <= src.size() - offset, where + ": compressed bytes outside buffer " +
                                                                      std::to_string(source));
    require(stride >= 1 && stride <= 256 && count <= (uint64_t(1) << 32), where + ": bad byteStride or count");
    size_t target_buffer = size_t(view["buffer"].get<uint64_t>());
    uint64_t target_offset = get_uint(view, "byteOffset", 0, where);
    uint64_t target_length = view["byteLength"].get<uint64_t>();
    require(count * stride == target_length,
            where + ": count * byteStride (" + std::to_string(count * stride) + ") != bufferView byteLength (" +
                std::to_string(target_length) + ")");
    // check_buffer_views already placed [target_offset, +target_length) inside the target buffer.
    uint8_t* out = doc.buffers[target_buffer].data() + target_offset;
    const unsigned char* in = src.data() + offset;
    const std::string& m = mode->get_ref<const std::string&>();
    int rc;
    if (m == "ATTRIBUTES") {
      require(stride % 4 == 0, where + ": ATTRIBUTES byteStride must be a multiple of 4");
      rc = meshopt_decodeVertexBuffer(out, size_t(count), size_t(stride), in, size_t(length));
    } else if (m == "TRIANGLES") {
      require((stride == 2 || stride == 4) && count % 3 == 0, where + ": bad TRIANGLES stride or count");
      rc = meshopt_decodeIndexBuffer(out, size_t(count), size_t(stride), in, size_t(length));
    } else if (m == "INDICES") {
      require(stride == 2 || stride == 4, where + ": bad INDICES stride");
      rc = meshopt_decodeIndexSequence(out, size_t(count), size_t(stride), in, size_t(length));
    } else {
      throw Error(where + ": unknown mode " + m);
    }
    require(rc == 0, where + ": corrupt compressed data (meshopt error " + std::to_string(rc) + ")");
    if (filter == "OCTAHEDRAL") {
      require(stride == 4 || stride == 8, where + ": OCTAHEDRAL needs byteStride 4 or 8");
      meshopt_decodeFilterOct(out, size_t(count), size_t(stride));
    } else if (filter == "QUATERNION") {
      require(stride == 8, where + ": QUATERNION needs byteStride 8");
      meshopt_decodeFilterQuat(out, size_t(count), size_t(stride));
    } else if (filter == "EXPONENTIAL") {
      require(stride % 4 == 0, where + ": EXPONENTIAL needs a byteStride multiple of 4");
      meshopt_decodeFilterExp(out, size_t(count), size_t(stride));
    } else {
      require(filter == "NONE", where + ": unknown filter " + filter);
    }
    remove_extension_object(view, kName);
  }
  size_t buffers = array_size(root, "buffers", doc.name);
  for (size_t i = 0; i < buffers; ++i) {
    json& buffer = root["buffers"][i];
    if (member(buffer, "extensions") && member(buffer["extensions"], kName)) {
      any = true;
      remove_extension_object(buffer, kName);
    }
  }
  if (any) doc.decoded_extensions.push_back(kName);
  if (any || has_extension_declared(root, "extensionsUsed", kName)) remove_extension_declaration(root, kName);
}

}  // namespace strata::gltf::detail
