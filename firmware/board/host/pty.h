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

/* With link != NULL: makes link a symbolic link to the pty at name (replacing what link was);
 * a failure is reported on stderr as "PROG: symlink: why" and the program goes on. */
void pty_link(const char *prog, const char *name, const char *link);

#endif
