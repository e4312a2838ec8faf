#define _DEFAULT_SOURCE /* cfmakeraw, B230400 */
#include "link/serial.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

static speed_t baud_code(int baud)
{
    switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    default: return 0;
    }
}

int dlink_serial_init(dlink_serial_t *s, const char *path, int baud)
{
    memset(s, 0, sizeof *s);
    s->fd = -1;
    s->reopen_us = 200000;
    if (!path || strlen(path) >= sizeof s->path || baud_code(baud) == 0)
        return DLINK_ERR_ARG;
    snprintf(s->path, sizeof s->path, "%s", path);
    s->baud = baud;
    return DLINK_OK;
}

int dlink_serial_is_open(const dlink_serial_t *s) { return s->fd >= 0; }

void dlink_serial_close(dlink_serial_t *s, int64_t now_us)
{
    if (s->fd >= 0)
        close(s->fd);
    s->fd = -1;
    s->next_try_us = now_us + s->reopen_us;
}

int dlink_serial_service(dlink_serial_t *s, int64_t now_us)
{
    if (s->fd >= 0 || now_us < s->next_try_us)
        return 0;
    s->next_try_us = now_us + s->reopen_us;
    int fd = open(s->path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return 0;
    /* A pty whose master has gone still opens on some systems but hangs up at once: treat an
     * immediate POLLHUP as "not there yet". */
    struct pollfd p = {.fd = fd, .events = POLLIN};
    if (poll(&p, 1, 0) == 1 && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) {
        close(fd);
        return 0;
    }
    struct termios t;
    if (tcgetattr(fd, &t) == 0) {
        cfmakeraw(&t);
        t.c_cflag |= CLOCAL | CREAD;
        t.c_cflag &= ~(tcflag_t)CRTSCTS;
        t.c_cc[VMIN] = 0;
        t.c_cc[VTIME] = 0;
        cfsetispeed(&t, baud_code(s->baud));
        cfsetospeed(&t, baud_code(s->baud));
        tcsetattr(fd, TCSANOW, &t);
        tcflush(fd, TCIFLUSH); /* bytes from before we came are not ours */
    }
    s->fd = fd;
    s->opens++;
    return 1;
}

int dlink_serial_write(dlink_serial_t *s, const void *buf, size_t n, int64_t now_us)
{
    if (s->fd < 0) {
        s->tx_dropped += (uint32_t)n;
        return DLINK_ERR_CLOSED;
    }
    ssize_t k = write(s->fd, buf, n);
    if (k < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
            s->tx_dropped += (uint32_t)n;
            return DLINK_OK;
        }
        s->errors++;
        s->tx_dropped += (uint32_t)n;
        dlink_serial_close(s, now_us);
        return DLINK_ERR_IO;
    }
    if ((size_t)k < n)
        s->tx_dropped += (uint32_t)(n - (size_t)k);
    return DLINK_OK;
}

int dlink_serial_read(dlink_serial_t *s, uint8_t *buf, size_t cap, int64_t now_us)
{
    if (s->fd < 0)
        return DLINK_ERR_CLOSED;
    ssize_t k = read(s->fd, buf, cap);
    if (k > 0)
        return (int)k;
    if (k == 0 || errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
        /* Raw mode with VMIN = VTIME = 0 reads 0 when nothing waits; a device that hung up
         * (rfcomm link lost) also reads 0, so ask poll which one it is. */
        struct pollfd p = {.fd = s->fd, .events = POLLIN};
        if (poll(&p, 1, 0) == 1 && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) {
            s->errors++;
            dlink_serial_close(s, now_us);
            return DLINK_ERR_IO;
        }
        return 0;
    }
    /* EIO: the pty master closed (emulator gone), or the device failed. */
    s->errors++;
    dlink_serial_close(s, now_us);
    return DLINK_ERR_IO;
}
