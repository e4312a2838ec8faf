#define _DEFAULT_SOURCE /* cfmakeraw, B230400 */
#include "cli/io.h"
#include "robot/port.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

int64_t robot_now_us(void) { return io_now_us(); }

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

robot_status_t robot_port_init(robot_port_t *p, const char *path, int baud)
{
    memset(p, 0, sizeof *p);
    p->fd = -1;
    p->reopen_us = 200000;
    if (!path || !path[0] || strlen(path) >= sizeof p->path || baud_code(baud) == 0)
        return ROBOT_ERR_ARG;
    snprintf(p->path, sizeof p->path, "%s", path);
    p->baud = baud;
    return ROBOT_OK;
}

robot_status_t robot_port_check_path(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return ROBOT_OK; /* not there yet: a port that appears later is fine */
    if (!S_ISCHR(st.st_mode))
        return ROBOT_ERR_NOT_TTY;
    int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return ROBOT_OK; /* exists but cannot be opened now (busy, a pty without master) */
    int tty = isatty(fd);
    close(fd);
    return tty ? ROBOT_OK : ROBOT_ERR_NOT_TTY;
}

robot_status_t robot_port_open(robot_port_t *p)
{
    if (p->fd >= 0)
        return ROBOT_OK;
    int fd = open(p->path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return ROBOT_ERR_IO;
    /* A pty whose master has gone may still open but hangs up at once: not there yet. */
    struct pollfd pf = {.fd = fd, .events = POLLIN};
    if (poll(&pf, 1, 0) == 1 && (pf.revents & (POLLHUP | POLLERR | POLLNVAL))) {
        close(fd);
        errno = EIO;
        return ROBOT_ERR_IO;
    }
    struct termios t;
    if (tcgetattr(fd, &t) != 0) {
        close(fd);
        errno = ENOTTY;
        return ROBOT_ERR_NOT_TTY;
    }
    cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~(tcflag_t)CRTSCTS;
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    cfsetispeed(&t, baud_code(p->baud));
    cfsetospeed(&t, baud_code(p->baud));
    tcsetattr(fd, TCSANOW, &t);
    tcflush(fd, TCIFLUSH); /* bytes from before this session are not ours */
    p->fd = fd;
    p->opens++;
    return ROBOT_OK;
}

int robot_port_is_open(const robot_port_t *p) { return p->fd >= 0; }

void robot_port_close(robot_port_t *p, int64_t now_us)
{
    if (p->fd >= 0)
        close(p->fd);
    p->fd = -1;
    p->next_try_us = now_us + p->reopen_us;
}

int robot_port_service(robot_port_t *p, int64_t now_us)
{
    if (p->fd >= 0 || now_us < p->next_try_us)
        return 0;
    p->next_try_us = now_us + p->reopen_us;
    return robot_port_open(p) == ROBOT_OK;
}

robot_status_t robot_port_write(robot_port_t *p, const void *buf, size_t n, int64_t now_us)
{
    if (p->fd < 0) {
        p->tx_dropped += (uint32_t)n;
        return ROBOT_ERR_CLOSED;
    }
    ssize_t k = write(p->fd, buf, n);
    if (k < 0) {
        p->tx_dropped += (uint32_t)n;
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
            return ROBOT_OK;
        p->errors++;
        robot_port_close(p, now_us);
        return ROBOT_ERR_IO;
    }
    if ((size_t)k < n)
        p->tx_dropped += (uint32_t)(n - (size_t)k);
    return ROBOT_OK;
}

robot_status_t robot_port_write_all(robot_port_t *p, const void *buf, size_t n, int timeout_ms)
{
    const uint8_t *b = buf;
    int64_t end = robot_now_us() + (int64_t)timeout_ms * 1000;
    while (n) {
        if (p->fd < 0)
            return ROBOT_ERR_CLOSED;
        ssize_t k = write(p->fd, b, n);
        if (k < 0) {
            if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
                p->errors++;
                robot_port_close(p, robot_now_us());
                return ROBOT_ERR_IO;
            }
            int64_t left = end - robot_now_us();
            if (left <= 0)
                return ROBOT_ERR_TIMEOUT;
            struct pollfd pf = {.fd = p->fd, .events = POLLOUT};
            poll(&pf, 1, left > 50000 ? 50 : (int)(left / 1000) + 1);
            continue;
        }
        b += k;
        n -= (size_t)k;
    }
    return ROBOT_OK;
}

int robot_port_read(robot_port_t *p, uint8_t *buf, size_t cap, int64_t now_us)
{
    if (p->fd < 0)
        return ROBOT_ERR_CLOSED;
    ssize_t k = read(p->fd, buf, cap);
    if (k > 0)
        return (int)k;
    if (k == 0 || errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
        /* Raw mode with VMIN = VTIME = 0 reads 0 when nothing waits; a device that hung up
         * (rfcomm link lost) reads 0 too, so ask poll which one it is. */
        struct pollfd pf = {.fd = p->fd, .events = POLLIN};
        if (poll(&pf, 1, 0) == 1 && (pf.revents & (POLLHUP | POLLERR | POLLNVAL))) {
            p->errors++;
            robot_port_close(p, now_us);
            return ROBOT_ERR_IO;
        }
        return 0;
    }
    /* EIO: the pty master closed (emulator gone), or the device failed. */
    p->errors++;
    robot_port_close(p, now_us);
    return ROBOT_ERR_IO;
}

int robot_port_wait(robot_port_t *p, int timeout_ms)
{
    if (p->fd < 0)
        return ROBOT_ERR_CLOSED;
    struct pollfd pf = {.fd = p->fd, .events = POLLIN};
    return poll(&pf, 1, timeout_ms < 0 ? 0 : timeout_ms) > 0 ? 1 : 0;
}

void robot_port_drain(robot_port_t *p)
{
    if (p->fd >= 0)
        tcdrain(p->fd);
}
