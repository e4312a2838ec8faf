#define _XOPEN_SOURCE 700
#include "board_host.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "fw/hal.h"
#include "fw/proto_msg.h"
#include "pty.h"

static uint8_t flash[2][BOARD_HOST_SLOT_BYTES];
static char flash_path[512];
static int fail_after = -1;
static uint32_t nwrites;
static int rx_fd = -1, tx_fd = -1, pty_slave = -1;
static int16_t wheels[2];
static int print_wheels;
static int clock_manual;
static uint32_t clock_ms;
static struct timespec t0;
static int flash_ready;

static void flash_init_once(void)
{
    if (!flash_ready) {
        memset(flash, 0xFF, sizeof flash);
        flash_ready = 1;
    }
}

void board_host_flash_reset(void)
{
    memset(flash, 0xFF, sizeof flash);
    flash_ready = 1;
    flash_path[0] = '\0';
    fail_after = -1;
}

static int flash_save(void)
{
    if (!flash_path[0])
        return 0;
    char tmp[600];
    snprintf(tmp, sizeof tmp, "%s.tmp", flash_path);
    FILE *f = fopen(tmp, "wb");
    if (!f)
        return -1;
    size_t n = fwrite(flash, 1, sizeof flash, f);
    if (fclose(f) != 0 || n != sizeof flash)
        return -1;
    return rename(tmp, flash_path);
}

int board_host_flash_file(const char *path)
{
    flash_init_once();
    snprintf(flash_path, sizeof flash_path, "%s", path);
    FILE *f = fopen(path, "rb");
    if (!f)
        return errno == ENOENT ? flash_save() : -1;
    uint8_t *buf = malloc(sizeof flash + 1);
    size_t n = buf ? fread(buf, 1, sizeof flash + 1, f) : 0;
    fclose(f);
    int ok = buf && n == sizeof flash;
    if (ok)
        memcpy(flash, buf, sizeof flash);
    free(buf);
    return ok ? 0 : -1;
}

void board_host_flash_fail_after(int n) { fail_after = n; }
uint8_t *board_host_flash_slot(uint8_t slot) { flash_init_once(); return flash[slot & 1]; }
uint32_t board_host_flash_writes(void) { return nwrites; }

fw_addr_t hal_slot_addr(uint8_t slot)
{
    flash_init_once();
    return FW_ADDR_OF(flash[slot & 1]);
}

uint32_t hal_slot_bytes(void) { return BOARD_HOST_SLOT_BYTES; }

hal_status_t hal_flash_write_page(uint8_t slot, uint16_t page, const uint8_t *data)
{
    flash_init_once();
    if (slot > 1 || (uint32_t)(page + 1u) * HAL_FLASH_PAGE_BYTES > BOARD_HOST_SLOT_BYTES)
        return HAL_ERR_FLASH;
    if (fail_after == 0)
        return HAL_ERR_FLASH;
    if (fail_after > 0)
        fail_after--;
    memcpy(flash[slot] + (size_t)page * HAL_FLASH_PAGE_BYTES, data, HAL_FLASH_PAGE_BYTES);
    nwrites++;
    if (flash_save() != 0)
        return HAL_ERR_FLASH;
    return HAL_OK;
}

int board_host_uart_pty(char *name, size_t cap)
{
    int m = pty_open_raw(name, cap, &pty_slave);
    if (m < 0)
        return -1;
    rx_fd = tx_fd = m;
    return 0;
}

void board_host_uart_fds(int rfd, int tfd)
{
    rx_fd = rfd;
    tx_fd = tfd;
    if (rfd >= 0)
        fcntl(rfd, F_SETFL, fcntl(rfd, F_GETFL) | O_NONBLOCK);
}

void board_host_wait_input(int ms)
{
    if (rx_fd < 0) {
        if (ms > 0) {
            struct timespec t = {.tv_sec = ms / 1000, .tv_nsec = (long)(ms % 1000) * 1000000L};
            nanosleep(&t, NULL);
        }
        return;
    }
    struct pollfd p = {.fd = rx_fd, .events = POLLIN};
    poll(&p, 1, ms);
}

void board_host_wheels(int16_t *left, int16_t *right)
{
    *left = wheels[0];
    *right = wheels[1];
}

void board_host_print_wheels(int on) { print_wheels = on; }
void board_host_clock_manual(int on) { clock_manual = on; }
void board_host_clock_advance(uint32_t ms) { clock_ms += ms; }

void hal_init(void)
{
    flash_init_once();
    clock_gettime(CLOCK_MONOTONIC, &t0);
}

int hal_uart_getc(void)
{
    if (rx_fd < 0)
        return -1;
    uint8_t c;
    ssize_t n = read(rx_fd, &c, 1);
    return n == 1 ? c : -1;
}

void hal_uart_write(const uint8_t *b, uint16_t n)
{
    while (tx_fd >= 0 && n) {
        ssize_t k = write(tx_fd, b, n);
        if (k < 0) {
            if (errno == EAGAIN || errno == EINTR) {
                struct pollfd p = {.fd = tx_fd, .events = POLLOUT};
                poll(&p, 1, 10);
                continue;
            }
            return;
        }
        b += k;
        n = (uint16_t)(n - (uint16_t)k);
    }
}

uint32_t hal_millis(void)
{
    if (clock_manual)
        return clock_ms;
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (uint32_t)((t.tv_sec - t0.tv_sec) * 1000 + (t.tv_nsec - t0.tv_nsec) / 1000000);
}

void hal_wheels_set(int16_t left, int16_t right)
{
    if (print_wheels && (left != wheels[0] || right != wheels[1])) {
        printf("wheels %d %d t=%u\n", left, right, (unsigned)hal_millis());
        fflush(stdout);
    }
    wheels[0] = left;
    wheels[1] = right;
}

void hal_cycles_start(void) {}
uint32_t hal_cycles_stop(void) { return 0; }
void hal_idle(void) { board_host_wait_input(clock_manual ? 0 : 1); }
uint8_t hal_board_id(void) { return PROTO_BOARD_HOST; }
