/* An application in C built against an installed strata with pkg-config (scripts/test-install.sh):
 * consumer FILE.glb prints, per compressed primitive, its counts and one FNV-1a hash of the
 * bytes of every decoded frame, the same lines as the C++ consumer (../cxx). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <strata/strata_c.h>

static uint64_t fnv1a(uint64_t h, const void* data, size_t size) {
  const unsigned char* p = (const unsigned char*)data;
  size_t i;
  for (i = 0; i < size; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

int main(int argc, char** argv) {
  FILE* f;
  long size;
  uint8_t* bytes;
  char error[256];
  strata_file* file;
  size_t i;
  if (argc != 2) {
    fprintf(stderr, "usage: consumer FILE.glb\n");
    return 2;
  }
  if (STRATA_VERSION != STRATA_VERSION_MAJOR * 10000 + STRATA_VERSION_MINOR * 100 + STRATA_VERSION_PATCH) return 1;
  f = fopen(argv[1], "rb");
  if (!f || fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) return 1;
  bytes = (uint8_t*)malloc((size_t)size + 1);
  if (!bytes || fread(bytes, 1, (size_t)size, f) != (size_t)size) return 1;
  fclose(f);
  file = strata_open(bytes, (size_t)size, NULL, NULL, error, sizeof error);
  if (!file) {
    fprintf(stderr, "%s: %s\n", argv[1], error);
    return 1;
  }
  for (i = 0; i < strata_primitive_count(file); ++i) {
    strata_primitive_info info;
    strata_decoder* decoder;
    float* frame;
    uint32_t index = 0;
    uint64_t hash = 14695981039346656037ull;
    int got;
    if (strata_get_primitive_info(file, i, &info) != 0) return 1;
    printf("primitive %d/%d: %u vertices, %u triangles, %u frames, %u layers\n", info.mesh, info.primitive,
           (unsigned)info.vertex_count, (unsigned)info.triangle_count, (unsigned)info.frame_count,
           (unsigned)info.layer_count);
    decoder = strata_decoder_create(file, i, 0, 0, 0, 0, error, sizeof error);
    frame = (float*)malloc((size_t)info.vertex_count * 3 * sizeof(float));
    if (!decoder || !frame) {
      fprintf(stderr, "%s\n", error);
      return 1;
    }
    while ((got = strata_decoder_next(decoder, frame, &index, error, sizeof error)) == 1)
      hash = fnv1a(hash, frame, (size_t)info.vertex_count * 3 * sizeof(float));
    if (got < 0) {
      fprintf(stderr, "%s\n", error);
      return 1;
    }
    printf("frames hash %016llx, last frame %u\n", (unsigned long long)hash, (unsigned)index);
    free(frame);
    strata_decoder_destroy(decoder);
  }
  strata_close(file);
  free(bytes);
  return 0;
}
