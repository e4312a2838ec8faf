/* Status codes shared by the simulators and the host libraries: 0 is success, negative values
 * name the error. */
#ifndef SIM_STATUS_H
#define SIM_STATUS_H

typedef enum {
    RL_OK = 0,
    RL_ERR_ARG = -1,       /* an argument is out of its documented range */
    RL_ERR_NOMEM = -2,     /* allocation failed (set-up time only) */
    RL_ERR_IO = -3,        /* read or write failed; errno says why */
    RL_ERR_FORMAT = -4,    /* a file is not of the expected format (bad magic, version, sizes) */
    RL_ERR_CHECKSUM = -5,  /* a file's checksum does not match its contents */
    RL_ERR_TRUNCATED = -6, /* a file ends before its header says it should */
    RL_ERR_LIMIT = -7,     /* a size is over a compiled-in limit */
    RL_ERR_UNKNOWN = -8    /* no such name (a problem's scheme, preset or option) */
} rl_status_t;

/* A short English name of a status, for error messages. Never NULL. */
const char *rl_status_str(int status);

#endif
