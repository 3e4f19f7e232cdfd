/* strata_c.h is C99: this file is compiled -std=c99 -pedantic-errors (tests/CMakeLists.txt) and run
 * by ctest (c99.strata_c_h). It uses every declaration kind of the header and checks, on inputs
 * it makes itself, that failures come back as the documented codes with a message. */
#include <stdio.h>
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

int main(void) {
  static const uint8_t truncated_glb[12] = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 100, 0, 0, 0};
  static const char external[] =
      "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"uri\":\"missing.bin\",\"byteLength\":4}]}";
  char error[128];
  strata_file* file = NULL;
  strata_decoder* decoder = NULL;
  strata_buffer_callback callback = no_buffers;
  strata_primitive_info info;
  int status;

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
  strata_decoder_destroy(NULL);
  strata_close(NULL);
  if (failures == 0) printf("strata_c.h as C99: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
