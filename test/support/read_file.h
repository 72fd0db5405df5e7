/* Test helper: a whole file in a malloc'd buffer (NULL on failure). */
#ifndef RSP_TEST_READ_FILE_H
#define RSP_TEST_READ_FILE_H

#include <stddef.h>
#include <stdint.h>

uint8_t *test_read_file(const char *path, size_t *size);

#endif
