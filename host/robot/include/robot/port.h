/* The robot's serial line on the host: a termios device (/dev/rfcomm0 for the MiaBot's Bluetooth
 * serial port, a USB adapter) or the pseudo-terminal of drl-robot-emu / drl-avrsim, opened
 * non-blocking in raw 8N1 mode. The one place where the host sets a serial line up; the pty that
 * stands in for the robot's side is firmware/board/host/pty.c.
 *
 * On every open the input queue is flushed (bytes from before this session are not ours). The
 * port may go away and come back: a read error or hang-up closes it, and robot_port_service()
 * reopens the same path at most every reopen_us. Writes never block their caller (bytes that
 * cannot be queued are dropped and counted), except robot_port_write_all(), which waits up to a
 * deadline (uploads). Everything is inside the struct. */
#ifndef ROBOT_PORT_H
#define ROBOT_PORT_H

#include <stddef.h>
#include <stdint.h>

#include "robot/status.h"

typedef struct {
    char path[256];
    int baud;            /* 115200 (the MiaBot's); ignored by pseudo-terminals */
    int fd;              /* -1 while closed */
    int64_t next_try_us; /* earliest time of the next open attempt */
    int64_t reopen_us;   /* 200 ms */
    uint32_t opens;      /* successful opens */
    uint32_t errors;     /* read/write errors and hang-ups (failed opens are not counted) */
    uint32_t tx_dropped; /* bytes not written because the port was closed or full */
} robot_port_t;

/* Sets up p for path (not opened yet). ROBOT_OK or ROBOT_ERR_ARG (path too long, unsupported
 * baud rate: 9600, 19200, 38400, 57600, 115200, 230400). */
robot_status_t robot_port_init(robot_port_t *p, const char *path, int baud);

/* Checks that path, if it exists, is a terminal (serial device or pty): ROBOT_OK, ROBOT_OK also
 * when it does not exist (yet), ROBOT_ERR_NOT_TTY (e.g. /dev/null, a regular file). */
robot_status_t robot_port_check_path(const char *path);

/* Opens now: ROBOT_OK, ROBOT_ERR_IO (errno set) or ROBOT_ERR_NOT_TTY. */
robot_status_t robot_port_open(robot_port_t *p);

/* Opens the port if it is closed and the retry time has come (now_us: the caller's clock).
 * Returns 1 if it was (re)opened by this call, 0 otherwise. */
int robot_port_service(robot_port_t *p, int64_t now_us);

int robot_port_is_open(const robot_port_t *p);

/* Writes what can be written at once; the rest is dropped and counted. ROBOT_OK,
 * ROBOT_ERR_CLOSED, or ROBOT_ERR_IO (the port was closed because of it). */
robot_status_t robot_port_write(robot_port_t *p, const void *buf, size_t n, int64_t now_us);

/* Writes all n bytes, waiting up to timeout_ms for room. ROBOT_OK, ROBOT_ERR_IO,
 * ROBOT_ERR_CLOSED or ROBOT_ERR_TIMEOUT. */
robot_status_t robot_port_write_all(robot_port_t *p, const void *buf, size_t n, int timeout_ms);

/* Reads what is waiting (at most cap bytes). Bytes read (0: nothing waiting), ROBOT_ERR_CLOSED,
 * or ROBOT_ERR_IO (hang-up or error: the port is now closed). */
int robot_port_read(robot_port_t *p, uint8_t *buf, size_t cap, int64_t now_us);

/* Waits up to timeout_ms for input: 1 input (or hang-up) waiting, 0 none, ROBOT_ERR_CLOSED. */
int robot_port_wait(robot_port_t *p, int timeout_ms);

/* Waits until the bytes written have gone out (tcdrain). */
void robot_port_drain(robot_port_t *p);

/* Closes the port; robot_port_service() may reopen it after reopen_us. */
void robot_port_close(robot_port_t *p, int64_t now_us);

/* CLOCK_MONOTONIC in microseconds. */
int64_t robot_now_us(void);

#endif
