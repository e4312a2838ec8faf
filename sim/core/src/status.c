#include "sim/status.h"

const char *rl_status_str(int status)
{
    switch (status) {
    case RL_OK: return "ok";
    case RL_ERR_ARG: return "invalid argument";
    case RL_ERR_NOMEM: return "out of memory";
    case RL_ERR_IO: return "input/output error";
    case RL_ERR_FORMAT: return "not a file of the expected format";
    case RL_ERR_CHECKSUM: return "checksum mismatch (file corrupt)";
    case RL_ERR_TRUNCATED: return "file truncated";
    case RL_ERR_LIMIT: return "size over a compiled-in limit";
    case RL_ERR_UNKNOWN: return "no such name";
    default: return "unknown error";
    }
}
