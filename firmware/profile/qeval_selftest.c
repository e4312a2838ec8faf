/* An AVR program that checks the evaluator's assembly against its C on the chip itself
 * (tests/firmware/avr_selftest.sh runs it in drl-avrprof): qeval_fix_all (mac_avr.S), the
 * robot's state conversion, against qeval_fix_from_f32 (core.c, compiled for the AVR; tested
 * on the host against double-precision arithmetic) for every dimension, on hand-picked
 * patterns (zeros, subnormals, NaN and infinities, values at the saturation edge and at
 * rounding ties) and 16 320 pseudo-random ones, with xshift from -20 to 30. It ends in
 * selftest_failed() at the first difference, else after selftest_passed(): the simulation stops
 * at a sleep in one of them, so the stop address names the result. Not part of the robot's
 * firmware. */
#include <avr/interrupt.h>
#include <avr/sleep.h>
#include <string.h>

#include "fw/qeval.h"

#include "../qeval/mac.h"

volatile uint32_t selftest_bad_bits;
volatile int8_t selftest_bad_shift;

__attribute__((noreturn)) void selftest_failed(void);
__attribute__((noreturn)) void selftest_passed(void);

/* in each function itself, so that the stop address tells them apart */
#define STOP()                                                                                     \
    do {                                                                                           \
        cli();                                                                                     \
        sleep_enable();                                                                            \
        sleep_cpu();                                                                               \
        for (;;) {                                                                                 \
        }                                                                                          \
    } while (0)

__attribute__((noinline, noreturn)) void selftest_failed(void) { STOP(); }
__attribute__((noinline, noreturn)) void selftest_passed(void) { STOP(); }

static const uint32_t edge[] = {
    0x00000000ul, 0x80000000ul, 0x00000001ul, 0x807FFFFFul, 0x00800000ul, 0x80800000ul,
    0x7F800000ul, 0xFF800000ul, 0x7FC00000ul, 0xFFFFFFFFul, 0x7F7FFFFFul, 0xFF7FFFFFul,
    0x3F800000ul, 0xBF800000ul, 0x3F000000ul, 0x3EFFFFFFul, 0x3FC00000ul, 0x40200000ul,
    0x4E800000ul, 0x4E7FFFFFul, 0xCE800000ul, 0x4EFFFFFFul, 0x34000000ul, 0x33FFFFFFul,
    0x33800000ul, 0x337FFFFFul, 0x3A800001ul, 0xBA7FFFFFul, 0x45FFFFFFul, 0x4B000000ul,
};

/* Checks four patterns as one state of four dimensions with the shifts xs[0..3]. */
static void check4(const uint32_t *bits, const int8_t *xs)
{
    static qeval_policy_t p;
    p.ndims = 4;
    for (uint8_t d = 0; d < 4; d++)
        p.dim[d].xshift = xs[d];
    int32_t got[4], want[4];
    memset(got, 0x5A, sizeof got);
    memset(want, 0x5A, sizeof want);
    uint8_t bad = 0;
    for (uint8_t d = 0; d < 4 && !bad; d++)
        bad = qeval_fix_from_f32(bits[d], xs[d], &want[d]) != QEVAL_OK;
    if (qeval_fix_all(&p, bits, got) != bad || memcmp(got, want, sizeof got) != 0) {
        selftest_bad_bits = bits[0];
        selftest_bad_shift = xs[0];
        selftest_failed();
    }
}

int main(void)
{
    uint32_t lcg = 12345u;
    for (int8_t s = -20; s <= 30; s++) {
        int8_t xs[4] = {s, (int8_t)(s + 1), (int8_t)(s - 3), (int8_t)(s + 7)};
        for (uint8_t i = 0; i < sizeof edge / sizeof edge[0]; i++) {
            uint32_t b[4] = {edge[i], edge[(i + 7) % 30], edge[(i + 13) % 30], 0x3F800000ul};
            check4(b, xs);
        }
        for (uint16_t k = 0; k < 80; k++) {
            uint32_t b[4];
            for (uint8_t d = 0; d < 4; d++) {
                lcg = lcg * 1664525ul + 1013904223ul;
                /* exponents where the conversion does something: within 2^-40 .. 2^40 */
                uint32_t e = 87u + (uint8_t)(lcg >> 24) % 80u;
                b[d] = (lcg & 0x807FFFFFul) | e << 23;
            }
            check4(b, xs);
        }
    }
    selftest_passed();
}
