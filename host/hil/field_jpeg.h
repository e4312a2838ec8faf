/* JPEG encoding of a BGR frame for drl-field (C++ inside, because OpenCV is). */
#ifndef HIL_FIELD_JPEG_H
#define HIL_FIELD_JPEG_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Encodes width x height BGR pixels (rows stride bytes apart) at quality 1..100. *out points
 * at an internal buffer valid until the next call. Returns 0 or -1. Not thread-safe. */
int field_jpeg_encode(const uint8_t *bgr, int width, int height, size_t stride, int quality,
                      const uint8_t **out, size_t *len);

#ifdef __cplusplus
}
#endif

#endif
