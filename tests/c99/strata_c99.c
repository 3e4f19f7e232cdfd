/* strata_c.h is C99: this file is compiled -std=c99 -pedantic-errors (tests/CMakeLists.txt) and run
 * by ctest (c99.strata_c_h). It uses every declaration kind of the header and checks, on inputs
 * it makes itself, that failures come back as the documented codes with a message. Each file
 * named on the command line (compressed by the test's fixture, tests/CMakeLists.txt) is decoded
 * sequentially, then after seeks. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "strata/strata_c.h"

static int failures = 0;

static void expect(int condition, const char* what) {
  if (!condition) {
    fprintf(stderr, "FAILED: %s\n", what);
    ++failures;
  }
}

static int no_buffers(void* user, const char* uri, const uint8_t** data, size_t* size) {
  (void)user;
  (void)uri;
  (void)data;
  (void)size;
  return 1;
}

/* The whole file (NULL when it cannot be read); *size its bytes. */
static uint8_t* read_file(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  uint8_t* bytes = NULL;
  long n;
  if (!f) return NULL;
  if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) > 0 && fseek(f, 0, SEEK_SET) == 0) {
    bytes = (uint8_t*)malloc((size_t)n);
    if (bytes && fread(bytes, 1, (size_t)n, f) != (size_t)n) {
      free(bytes);
      bytes = NULL;
    }
    *size = (size_t)n;
  }
  fclose(f);
  return bytes;
}

/* After strata_decoder_seek(k), strata_decoder_next gives frame k and then k + 1 with the bytes of
 * a sequential decode; a frame out of range is STRATA_ERROR_INVALID_ARGUMENT and the decoder goes on. */
static void check_seek(const char* path) {
  char error[256];
  size_t size = 0, values, t;
  uint8_t* bytes = read_file(path, &size);
  strata_file* file = NULL;
  strata_decoder* decoder = NULL;
  strata_primitive_info info;
  float *all, *frame;
  uint32_t index = 0, k, n = 0;
  const uint32_t targets[] = {5, 40, 3, 3, 0, 59, 17, 16, 1};
  if (!bytes) {
    fprintf(stderr, "cannot read %s\n", path);
    ++failures;
    return;
  }
  error[0] = '\0';
  expect(strata_open_status(bytes, size, NULL, NULL, 1u << 30, &file, error, sizeof error) == STRATA_OK, error);
  if (!file || strata_get_primitive_info(file, 0, &info) != STRATA_OK || info.frame_count < 60) {
    expect(0, "a compressed file of at least 60 frames");
    strata_close(file);
    free(bytes);
    return;
  }
  values = (size_t)info.vertex_count * 3;
  all = (float*)malloc(values * info.frame_count * sizeof(float));
  frame = (float*)malloc(values * sizeof(float));
  decoder = strata_decoder_create(file, 0, 0, 0, 0, 0, error, sizeof error);
  expect(all && frame && decoder, "a decoder");
  if (all && frame && decoder) {
    while (n < info.frame_count && strata_decoder_next(decoder, all + values * n, &index, error, sizeof error) == 1)
      expect(index == n++, "sequential frames in display order");
    expect(n == info.frame_count, "every frame decodes");
    for (t = 0; t < sizeof targets / sizeof targets[0]; ++t) {
      expect(strata_decoder_seek(decoder, targets[t], error, sizeof error) == STRATA_OK, "seek to a frame");
      for (k = targets[t]; k < targets[t] + 2 && k < info.frame_count; ++k) {
        expect(strata_decoder_next(decoder, frame, &index, error, sizeof error) == 1 && index == k,
               "next() gives the frame sought, then the one after it");
        expect(memcmp(frame, all + values * k, values * sizeof(float)) == 0, "the bytes of the sequential decode");
      }
    }
    error[0] = '\0';
    expect(strata_decoder_seek(decoder, info.frame_count, error, sizeof error) == STRATA_ERROR_INVALID_ARGUMENT &&
               error[0] != '\0',
           "a seek past the last frame is an invalid argument");
    expect(strata_decoder_next(decoder, frame, &index, error, sizeof error) == 1 && index == 3,
           "and the decoder goes on (frame 3 after 1, 2)");
    expect(memcmp(frame, all + values * 3, values * sizeof(float)) == 0, "with the bytes of frame 3");
  }
  printf("%s: %u frames of %u vertices, seeks checked\n", path, (unsigned)n, (unsigned)info.vertex_count);
  strata_decoder_destroy(decoder);
  strata_close(file);
  free(frame);
  free(all);
  free(bytes);
}

int main(int argc, char** argv) {
  static const uint8_t truncated_glb[12] = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 100, 0, 0, 0};
  static const char external[] =
      "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"uri\":\"missing.bin\",\"byteLength\":4}]}";
  char error[128];
  strata_file* file = NULL;
  strata_decoder* decoder = NULL;
  strata_buffer_callback callback = no_buffers;
  strata_primitive_info info;
  int status, i;

  expect(strata_version() == STRATA_VERSION, "the library's version is the header's");
  error[0] = '\0';
  status = strata_open_status(truncated_glb, sizeof truncated_glb, NULL, NULL, 1u << 30, &file, error, sizeof error);
  expect(status == STRATA_ERROR_CORRUPT && file == NULL && error[0] != '\0', "a truncated GLB is corrupt");
  status = strata_open_status((const uint8_t*)external, strlen(external), callback, NULL, 1u << 30, &file, error,
                              sizeof error);
  expect(status == STRATA_ERROR_IO, "an external buffer the callback cannot give is an I/O error");
  expect(strata_open(truncated_glb, sizeof truncated_glb, NULL, NULL, NULL, 0) == NULL, "strata_open fails too");
  expect(strata_open_status(truncated_glb, 4, NULL, NULL, 0, NULL, error, sizeof error) == STRATA_ERROR_INVALID_ARGUMENT,
         "no output pointer");
  expect(strata_primitive_count(NULL) == 0, "no file, no primitives");
  expect(strata_get_primitive_info(NULL, 0, &info) == STRATA_ERROR_INVALID_ARGUMENT, "no file, no info");
  expect(strata_decoder_create_status(NULL, 0, 0, 0, 0, 0, &decoder, error, sizeof error) ==
             STRATA_ERROR_INVALID_ARGUMENT && decoder == NULL,
         "no file, no decoder");
  expect(strata_decoder_next(NULL, NULL, NULL, error, sizeof error) == STRATA_ERROR_INVALID_ARGUMENT, "no decoder");
  expect(strata_decoder_seek(NULL, 0, error, sizeof error) == STRATA_ERROR_INVALID_ARGUMENT, "no decoder to seek");
  strata_decoder_destroy(NULL);
  strata_close(NULL);
  for (i = 1; i < argc; ++i) check_seek(argv[i]);
  if (failures == 0) printf("strata_c.h as C99: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
