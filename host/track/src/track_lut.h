/* The tracker's colour table index (internal to drl_track): 6 bits per BGR channel, so a table
 * of 64^3 cells maps a pixel to its class bits or its colour likelihood (tracker.cpp builds the
 * tables; the pose fit reads them). */
#ifndef TRACK_TRACK_LUT_H
#define TRACK_TRACK_LUT_H

#include <cstdint>

constexpr int LUT_BITS = 6;
constexpr int LUT_SHIFT = 8 - LUT_BITS;

/* (b>>2)<<12 | (g>>2)<<6 | (r>>2) of the BGR pixel at p. */
inline int lut_index(const uint8_t *p)
{
    return ((p[0] >> LUT_SHIFT) << (2 * LUT_BITS)) | ((p[1] >> LUT_SHIFT) << LUT_BITS) |
           (p[2] >> LUT_SHIFT);
}

#endif
