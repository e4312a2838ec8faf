/* Hardware abstraction: what the application (fw/app.h) needs from a board. One interface,
 * a board file per target chosen at build time (board/atmega64, board/simavr, board/host).
 * Contracts hold on every board; units are those of the MiaBot ("[=l,r]" wheel speed units). */
#ifndef FW_HAL_H
#define FW_HAL_H

#include <stdint.h>

#include "fw/fwmem.h"

#define HAL_FLASH_PAGE_BYTES 256u /* SPM page of the ATmega64 and ATmega128 */

typedef enum {
    HAL_OK = 0,
    HAL_ERR_FLASH = -40, /* a page write failed or the address is outside a slot */
    HAL_ERR_IO = -41
} hal_status_t;

/* Clocks, serial port, wheels and flash ready; interrupts on. */
void hal_init(void);

/* Next received byte (0..255) of the host link, or -1 if none is waiting. Never blocks. */
int hal_uart_getc(void);

/* Sends n bytes to the host link; blocks until they are queued. */
void hal_uart_write(const uint8_t *b, uint16_t n);

/* Milliseconds since hal_init (wraps after 49 days). */
uint32_t hal_millis(void);

/* Sends wheel speeds to the wheel processor (clamped to +-HAL_WHEEL_MAX by the caller). */
void hal_wheels_set(int16_t left, int16_t right);
#define HAL_WHEEL_MAX 2000

/* CPU cycle counter for timing one decision: start, then stop returns the cycles in between
 * (0 where the board cannot count, e.g. the host). */
void hal_cycles_start(void);
uint32_t hal_cycles_stop(void);

/* Policy slots: two of hal_slot_bytes() each, page aligned, read through FW_RD* at
 * hal_slot_addr(slot). hal_flash_write_page erases and programs one page of a slot
 * (page 0 .. hal_slot_bytes()/HAL_FLASH_PAGE_BYTES - 1); data is HAL_FLASH_PAGE_BYTES. */
fw_addr_t hal_slot_addr(uint8_t slot);
uint32_t hal_slot_bytes(void);
hal_status_t hal_flash_write_page(uint8_t slot, uint16_t page, const uint8_t *data);

/* Called once per main-loop turn: kicks the hardware watchdog, may sleep until an interrupt. */
void hal_idle(void);

/* PROTO_BOARD_* of this board. */
uint8_t hal_board_id(void);

#endif
