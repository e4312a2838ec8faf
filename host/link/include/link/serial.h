/* The robot's serial line as drl-link sees it: a termios device (/dev/rfcomm0 for the MiaBot's
 * Bluetooth serial port, a USB adapter) or a pseudo-terminal path (drl-robot-emu, drl-avrsim),
 * opened non-blocking in raw 8N1 mode, that may go away and come back.
 *
 * The port never blocks its caller: writes that cannot be queued at once are dropped and
 * counted, a read error or hang-up closes the port, and dlink_serial_service() tries to reopen
 * the same path at most every reopen_ms. Everything is allocated inside the struct. */
#ifndef LINK_SERIAL_H
#define LINK_SERIAL_H

#include <stddef.h>
#include <stdint.h>

typedef enum {
    DLINK_OK = 0,
    DLINK_ERR_ARG = -1,    /* bad argument or option value */
    DLINK_ERR_IO = -2,     /* the device could not be opened, read or written */
    DLINK_ERR_CLOSED = -3, /* the port is not open (it went away; a reopen is pending) */
    DLINK_ERR_POLICY = -4, /* the policy file could not be loaded or does not fit the problem */
    DLINK_ERR_LCM = -5,    /* LCM could not be created or subscribed */
    DLINK_ERR_NOMEM = -6
} dlink_status_t;

typedef struct {
    char path[256];
    int baud;            /* 115200 (the MiaBot's); ignored by pseudo-terminals */
    int fd;              /* -1 while closed */
    int64_t next_try_us; /* earliest time of the next open attempt */
    int64_t reopen_us;   /* 200 ms */
    uint32_t opens;      /* successful opens */
    uint32_t errors;     /* failed opens are not counted; read/write errors and hang-ups are */
    uint32_t tx_dropped; /* bytes not written because the device was closed or full */
} dlink_serial_t;

/* Sets up s for path (not opened yet). Returns DLINK_OK or DLINK_ERR_ARG (path too long,
 * unsupported baud rate). */
int dlink_serial_init(dlink_serial_t *s, const char *path, int baud);

/* Opens the port if it is closed and the retry time has come (now_us: the caller's clock).
 * Returns 1 if it was (re)opened by this call, 0 otherwise. */
int dlink_serial_service(dlink_serial_t *s, int64_t now_us);

/* 1 while open. */
int dlink_serial_is_open(const dlink_serial_t *s);

/* Writes all n bytes or none (a short write closes nothing but counts the rest as dropped).
 * Returns DLINK_OK, DLINK_ERR_CLOSED, or DLINK_ERR_IO (the port was closed because of it). */
int dlink_serial_write(dlink_serial_t *s, const void *buf, size_t n, int64_t now_us);

/* Reads what is waiting (at most cap bytes). Returns bytes read (0: nothing waiting),
 * DLINK_ERR_CLOSED, or DLINK_ERR_IO (hang-up or error: the port is now closed). */
int dlink_serial_read(dlink_serial_t *s, uint8_t *buf, size_t cap, int64_t now_us);

/* Closes the port now; the next dlink_serial_service() after reopen_us may open it again. */
void dlink_serial_close(dlink_serial_t *s, int64_t now_us);

#endif
