#define _XOPEN_SOURCE 700 /* posix_openpt, grantpt, unlockpt, ptsname */
#include "pty.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

static int set_raw(int fd)
{
    struct termios t;
    if (tcgetattr(fd, &t) != 0)
        return -1;
    t.c_iflag &= ~(tcflag_t)(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON);
    t.c_oflag &= ~(tcflag_t)OPOST;
    t.c_lflag &= ~(tcflag_t)(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
    t.c_cflag &= ~(tcflag_t)(CSIZE | PARENB);
    t.c_cflag |= CS8;
    t.c_cc[VMIN] = 1;
    t.c_cc[VTIME] = 0;
    cfsetispeed(&t, B115200);
    cfsetospeed(&t, B115200);
    return tcsetattr(fd, TCSANOW, &t);
}

int pty_open_raw(char *name, size_t cap, int *slave)
{
    int m = posix_openpt(O_RDWR | O_NOCTTY);
    if (m < 0)
        return -1;
    const char *sn = grantpt(m) == 0 && unlockpt(m) == 0 ? ptsname(m) : NULL;
    int s = sn ? open(sn, O_RDWR | O_NOCTTY) : -1;
    if (s < 0 || set_raw(s) != 0) {
        if (s >= 0)
            close(s);
        close(m);
        return -1;
    }
    snprintf(name, cap, "%s", sn);
    fcntl(m, F_SETFL, fcntl(m, F_GETFL) | O_NONBLOCK);
    *slave = s;
    return m;
}

void pty_link(const char *prog, const char *name, const char *link)
{
    if (!link)
        return;
    unlink(link);
    if (symlink(name, link) != 0)
        fprintf(stderr, "%s: symlink: %s\n", prog, strerror(errno));
}
