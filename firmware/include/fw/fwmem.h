/* Reading policy bytes where they lie: in program memory on the AVR (LPM through avr-libc's
 * pgm_read_*), in ordinary memory on the host. A policy address is an fw_addr_t; all reads are
 * little-endian and need no alignment. Flash addresses on the robot stay below 64 KB (the policy
 * slots are placed there), so 16-bit near reads suffice. */
#ifndef FW_FWMEM_H
#define FW_FWMEM_H

#include <stdint.h>

#ifdef __AVR__
#include <avr/pgmspace.h>
typedef uint16_t fw_addr_t;
#define FW_RD8(a) pgm_read_byte((uint16_t)(a))
#define FW_RD16(a) pgm_read_word((uint16_t)(a))
#define FW_RD32(a) pgm_read_dword((uint16_t)(a))
#define FW_ADDR_OF(p) ((fw_addr_t)(uintptr_t)(p))
#else
#include <string.h>
typedef uintptr_t fw_addr_t;
static inline uint8_t fw_rd8(fw_addr_t a) { return *(const uint8_t *)a; }
static inline uint16_t fw_rd16(fw_addr_t a)
{
    const uint8_t *p = (const uint8_t *)a;
    return (uint16_t)(p[0] | (uint16_t)p[1] << 8);
}
static inline uint32_t fw_rd32(fw_addr_t a)
{
    const uint8_t *p = (const uint8_t *)a;
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
#define FW_RD8(a) fw_rd8(a)
#define FW_RD16(a) fw_rd16(a)
#define FW_RD32(a) fw_rd32(a)
#define FW_ADDR_OF(p) ((fw_addr_t)(uintptr_t)(p))
#endif

#endif
