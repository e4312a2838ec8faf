#define _XOPEN_SOURCE 700 /* posix_openpt, grantpt, unlockpt, ptsname */
#include "pty.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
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

/* Where a symbolic link points, or "" (not a link, unreadable). */
static void link_target(const char *link, char *out, size_t cap)
{
    const ssize_t n = readlink(link, out, cap - 1);
    out[n > 0 ? n : 0] = '\0';
}

int pty_link(const char *prog, const char *name, const char *link)
{
    if (!link)
        return 0;
    struct stat st;
    if (lstat(link, &st) == 0) {
        char target[256];
        link_target(link, target, sizeof target);
        if (!S_ISLNK(st.st_mode) || strncmp(target, "/dev/pts/", 9) != 0) {
            fprintf(stderr, "%s: --link %s: exists and is not an old pty link; not replacing "
                    "it (remove it or choose another name)\n", prog, link);
            return -1;
        }
        unlink(link);
    }
    if (symlink(name, link) != 0) {
        fprintf(stderr, "%s: --link %s: %s\n", prog, link, strerror(errno));
        return -1;
    }
    return 0;
}

void pty_unlink(const char *name, const char *link)
{
    if (!link)
        return;
    char target[256];
    link_target(link, target, sizeof target);
    if (!strcmp(target, name))
        unlink(link);
}
