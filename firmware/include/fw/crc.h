/* Checksums shared by host and firmware. Both are bitwise (no tables) so they cost no flash or
 * RAM on the robot; both can be run incrementally: pass the previous return value as crc. */
#ifndef FW_CRC_H
#define FW_CRC_H

#include <stddef.h>
#include <stdint.h>

#define CRC32_INIT 0u
#define CRC16_INIT 0xFFFFu

/* CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), identical to zlib's crc32():
 * crc32_update(CRC32_INIT, "123456789", 9) == 0xCBF43926. */
uint32_t crc32_update(uint32_t crc, const void *data, size_t n);

/* CRC-16/CCITT-FALSE (polynomial 0x1021, init 0xFFFF, no reflection, no final xor):
 * crc16_update(CRC16_INIT, "123456789", 9) == 0x29B1. */
uint16_t crc16_update(uint16_t crc, const void *data, size_t n);
uint16_t crc16_byte(uint16_t crc, uint8_t b);

#endif
