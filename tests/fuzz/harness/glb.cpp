// GLB framing (glb.h), glTF 2.0 "GLB File Format Specification".
#include "glb.h"

namespace strata_fuzz {

namespace {

constexpr uint32_t kMagic = 0x46546C67;      // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

uint32_t get_u32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

}  // namespace

bool split_gltf(const uint8_t* data, size_t size, GltfParts& parts) {
  parts = GltfParts();
  if (size < 4 || get_u32(data) != kMagic) {
    parts.json.assign(reinterpret_cast<const char*>(data), size);
    return true;
  }
  parts.glb = true;
  if (size < 20 || get_u32(data + 16) != kChunkJson) return false;
  size_t pos = 12;
  for (int chunk = 0; chunk < 2 && size - pos >= 8; ++chunk) {
    const uint32_t length = get_u32(data + pos);
    const uint32_t type = get_u32(data + pos + 4);
    pos += 8;
    if (length > size - pos) return false;
    if (chunk == 0) parts.json.assign(reinterpret_cast<const char*>(data + pos), length);
    if (chunk == 1 && type == kChunkBin) parts.bin.assign(data + pos, data + pos + length);
    pos += length;
  }
  return true;
}

std::vector<uint8_t> join_gltf(const GltfParts& parts) {
  if (!parts.glb) return std::vector<uint8_t>(parts.json.begin(), parts.json.end());
  const size_t json_length = (parts.json.size() + 3) / 4 * 4;
  const size_t bin_length = (parts.bin.size() + 3) / 4 * 4;
  const size_t total = 12 + 8 + json_length + (parts.bin.empty() ? 0 : 8 + bin_length);
  std::vector<uint8_t> out;
  out.reserve(total);
  put_u32(out, kMagic);
  put_u32(out, 2);
  put_u32(out, uint32_t(total));
  put_u32(out, uint32_t(json_length));
  put_u32(out, kChunkJson);
  out.insert(out.end(), parts.json.begin(), parts.json.end());
  out.resize(20 + json_length, ' ');
  if (!parts.bin.empty()) {
    put_u32(out, uint32_t(bin_length));
    put_u32(out, kChunkBin);
    out.insert(out.end(), parts.bin.begin(), parts.bin.end());
    out.resize(total, 0);
  }
  return out;
}

}  // namespace strata_fuzz
