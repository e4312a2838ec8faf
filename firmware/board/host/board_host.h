/* The host board: the robot's firmware as a POSIX program or inside unit tests. The serial port
 * is a pseudo-terminal (or any fd), the wheels are two numbers (optionally printed), the policy
 * flash is RAM, optionally kept in a file. These hooks exist only on this board. */
#ifndef BOARD_HOST_H
#define BOARD_HOST_H

#include <stddef.h>
#include <stdint.h>

#define BOARD_HOST_SLOT_BYTES 22528u /* as on the ATmega64 */

/* Erases both slots (all 0xFF) and forgets the backing file. */
void board_host_flash_reset(void);
/* Keeps the slots in path: loaded now if it exists (size must match), saved after each write. */
int board_host_flash_file(const char *path);
/* The next n page writes succeed, later ones fail (a power cut mid-upload); -1: never fail. */
void board_host_flash_fail_after(int n);
/* Raw slot memory, for tests that corrupt it. */
uint8_t *board_host_flash_slot(uint8_t slot);
uint32_t board_host_flash_writes(void);

/* Serial port: a new pseudo-terminal in raw mode; its slave name goes to name. Returns 0 or -1. */
int board_host_uart_pty(char *name, size_t cap);
/* Serial port on existing fds (tests: a socketpair or pipes); -1 disables that direction. */
void board_host_uart_fds(int rx_fd, int tx_fd);
/* Waits up to ms for input on the serial port (hal_idle uses 1 ms). */
void board_host_wait_input(int ms);

/* Wheels: the last command, and whether each change is printed to stdout. */
void board_host_wheels(int16_t *left, int16_t *right);
void board_host_print_wheels(int on);

/* Clock: real monotonic time by default; tests can drive it by hand. */
void board_host_clock_manual(int on);
void board_host_clock_advance(uint32_t ms);

#endif
