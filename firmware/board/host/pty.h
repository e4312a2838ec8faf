/* A pseudo-terminal that stands in for the robot's serial port on a host: shared by the host
 * board (drl-robot-emu) and drl-avrsim. */
#ifndef BOARD_HOST_PTY_H
#define BOARD_HOST_PTY_H

#include <stddef.h>

/* Opens a pty pair, writes the slave's path into name (cap bytes), sets the slave raw 8N1 at
 * 115200 and keeps it open in *slave (so the master stays readable with no client attached and
 * the raw settings hold for the client that opens it next), and makes the master non-blocking.
 * Returns the master fd, or -1 with errno set. */
int pty_open_raw(char *name, size_t cap, int *slave);

/* With link != NULL: makes link a symbolic link to the pty at name. An existing link is
 * replaced only when it is an old link of this kind (a symbolic link into /dev/pts/, left by
 * an earlier run); any other file there is the user's and is refused. Returns 0 (also for
 * link == NULL), or -1 after "PROG: --link PATH: why" on stderr. */
int pty_link(const char *prog, const char *name, const char *link);

/* At exit: removes link if it is still the symbolic link to name that pty_link made (never a
 * file that replaced it meanwhile). */
void pty_unlink(const char *name, const char *link);

#endif
