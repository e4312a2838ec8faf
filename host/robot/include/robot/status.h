/* Status codes of the host side of the robot link (port, client, policy checks). Their range,
 * -50..-69, is apart from the robot's own reply codes (fw/proto_msg.h: -1..-5 qeval, -10..-13
 * proto, -20..-29 store, -30.. app), so a number printed anywhere says who produced it. */
#ifndef ROBOT_STATUS_H
#define ROBOT_STATUS_H

typedef enum {
    ROBOT_OK = 0,
    ROBOT_ERR_IO = -50,       /* open, read or write failed (errno says why) */
    ROBOT_ERR_TIMEOUT = -51,  /* no reply within the timeout after all retries */
    ROBOT_ERR_REPLY = -52,    /* a reply that cannot be decoded */
    ROBOT_ERR_VERIFY = -53,   /* after an upload the robot's live policy is not the one sent */
    ROBOT_ERR_ARG = -54,      /* bad argument (path too long, baud rate, payload) */
    ROBOT_ERR_CLOSED = -55,   /* the port is not open (it went away; a reopen is pending) */
    ROBOT_ERR_NOT_TTY = -56,  /* the path is not a terminal (serial device or pty) */
    ROBOT_ERR_PROBLEM = -57,  /* the policy is for another problem than the robot's */
    ROBOT_ERR_ROBOT = -58     /* the robot refused a step; its own status is given beside */
} robot_status_t;

/* A sentence for any status a robot-link function or the robot itself returns: the host codes
 * above and the firmware's reply codes (qeval, proto, store, app). */
const char *robot_status_str(int status);

#endif
