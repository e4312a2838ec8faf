/* Private to firmware/qeval: the Gaussian table and its interpolation, inline so the
 * evaluator's per-core loop does not pay a call. Values are round(65536 exp(-(i/64)^2 / 2))
 * saturated to 65535, for i = 0..320 (z = 0..5): source data, not build output;
 * tests/firmware/test_qeval.c recomputes every entry with libm and fails if one differs. */
#ifndef QEVAL_GAUSS_H
#define QEVAL_GAUSS_H

#include "fw/qeval.h"

#ifdef __AVR__
#include <avr/pgmspace.h>
#define QEVAL_TABLE_ATTR PROGMEM
#define QEVAL_TABLE_RD(i) pgm_read_word(&gauss_tab[i])
#else
#define QEVAL_TABLE_ATTR
#define QEVAL_TABLE_RD(i) (gauss_tab[i])
#endif

static const uint16_t gauss_tab[QEVAL_TABLE_LEN] QEVAL_TABLE_ATTR = {
    65535, 65528, 65504, 65464, 65408, 65336, 65249, 65145, 65026, 64891,
    64741, 64575, 64394, 64198, 63987, 63760, 63520, 63264, 62995, 62711,
    62413, 62101, 61776, 61438, 61086, 60722, 60345, 59956, 59555, 59142,
    58717, 58282, 57835, 57378, 56911, 56434, 55947, 55450, 54945, 54431,
    53908, 53378, 52840, 52295, 51742, 51183, 50618, 50046, 49469, 48887,
    48300, 47708, 47112, 46512, 45908, 45301, 44692, 44079, 43465, 42849,
    42231, 41611, 40991, 40371, 39750, 39129, 38508, 37888, 37268, 36650,
    36034, 35419, 34806, 34195, 33587, 32982, 32379, 31780, 31185, 30593,
    30005, 29421, 28841, 28266, 27696, 27130, 26570, 26014, 25465, 24920,
    24382, 23849, 23322, 22801, 22287, 21778, 21276, 20781, 20292, 19810,
    19335, 18866, 18404, 17949, 17502, 17061, 16627, 16200, 15780, 15368,
    14963, 14564, 14173, 13789, 13412, 13043, 12680, 12324, 11976, 11634,
    11300, 10972, 10652, 10338, 10031,  9730,  9437,  9150,  8869,  8595,
     8328,  8067,  7812,  7563,  7321,  7084,  6854,  6629,  6410,  6197,
     5990,  5788,  5591,  5400,  5214,  5033,  4858,  4687,  4521,  4360,
     4204,  4052,  3905,  3762,  3624,  3490,  3360,  3234,  3112,  2994,
     2879,  2769,  2662,  2558,  2458,  2361,  2268,  2178,  2090,  2006,
     1925,  1846,  1771,  1698,  1627,  1559,  1494,  1431,  1370,  1312,
     1255,  1201,  1149,  1099,  1051,  1005,   960,   918,   876,   837,
      799,   763,   728,   695,   663,   632,   602,   574,   547,   521,
      496,   473,   450,   428,   408,   388,   369,   351,   333,   317,
      301,   286,   272,   258,   245,   232,   220,   209,   198,   188,
      178,   169,   160,   151,   143,   136,   128,   122,   115,   109,
      103,    97,    92,    87,    82,    77,    73,    69,    65,    61,
       58,    55,    51,    49,    46,    43,    41,    38,    36,    34,
       32,    30,    28,    26,    25,    23,    22,    21,    19,    18,
       17,    16,    15,    14,    13,    12,    12,    11,    10,    10,
        9,     8,     8,     7,     7,     6,     6,     6,     5,     5,
        5,     4,     4,     4,     3,     3,     3,     3,     3,     2,
        2,     2,     2,     2,     2,     2,     1,     1,     1,     1,
        1,     1,     1,     1,     1,     1,     1,     1,     1,     1,
        1,     0,     0,     0,     0,     0,     0,     0,     0,     0,
        0,
};

static inline uq0_16_t gauss_uq16(uint32_t z_uq12)
{
    if (z_uq12 >= ((uint32_t)QEVAL_ZMAX << 12))
        return 0;
    uint16_t z = (uint16_t)z_uq12; /* < 5 * 2^12 */
    uint16_t i = (uint16_t)(z >> QEVAL_TABLE_STEP_LOG2);
    uint8_t fr = (uint8_t)(z & ((1u << QEVAL_TABLE_STEP_LOG2) - 1u));
    uint16_t a = QEVAL_TABLE_RD(i);
    uint16_t b = QEVAL_TABLE_RD(i + 1u);
    /* the table falls monotonically, by at most QEVAL_TABLE_MAX_STEP per entry (the steepest
     * slope of exp(-z^2/2), e^-1/2 at z = 1, is 621 LSB per 1/64), so (a - b) * 63 + 32 fits
     * 16 bits: a 16-bit multiply on the AVR (tests/firmware/test_qeval.c checks the bound) */
    return (uq0_16_t)(a - (uint16_t)((uint16_t)((uint16_t)(a - b) * fr + 32u) >>
                                     QEVAL_TABLE_STEP_LOG2));
}

#endif
