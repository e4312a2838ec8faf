#include "robot/status.h"

#include "fw/proto.h"
#include "fw/proto_msg.h"
#include "fw/qeval.h"
#include "fw/store.h"

const char *robot_status_str(int st)
{
    switch (st) {
    case ROBOT_OK: return "ok";
    case ROBOT_ERR_IO: return "serial port error (open, read or write failed)";
    case ROBOT_ERR_TIMEOUT: return "no reply from the robot in time";
    case ROBOT_ERR_REPLY: return "a reply that cannot be decoded";
    case ROBOT_ERR_VERIFY: return "the robot's live policy is not the one sent";
    case ROBOT_ERR_ARG: return "bad argument";
    case ROBOT_ERR_CLOSED: return "the port is closed";
    case ROBOT_ERR_NOT_TTY: return "not a terminal (serial device or pty)";
    case ROBOT_ERR_PROBLEM: return "the policy is for another problem than the robot's";
    case ROBOT_ERR_ROBOT: return "the robot refused";
    case QEVAL_ERR_FORMAT: return "robot: bad policy format (magic, version, sizes or offsets)";
    case QEVAL_ERR_CRC: return "robot: policy CRC-32 mismatch";
    case QEVAL_ERR_LIMIT: return "robot: a policy count over the evaluator's limits";
    case QEVAL_ERR_ARG: return "robot: wrong number of state values, or NaN / infinite state";
    case QEVAL_ERR_NOFEATURE: return "robot: the state is outside the policy's feature grid";
    case PROTO_ERR_SPACE: return "robot: reply buffer too small";
    case PROTO_ERR_SHORT: return "robot: short payload";
    case PROTO_ERR_TYPE: return "robot: unknown message type";
    case PROTO_ERR_ARG: return "robot: bad frame argument";
    case STORE_ERR_NONE: return "robot: no valid policy in either slot";
    case STORE_ERR_SIZE: return "robot: the policy does not fit a slot, or is empty";
    case STORE_ERR_STATE: return "robot: chunk or commit without a begun upload";
    case STORE_ERR_OFFSET: return "robot: chunk at the wrong offset, or the upload is incomplete";
    case STORE_ERR_CRC: return "robot: the bytes received do not have the announced CRC-32 "
                               "(damaged on the way)";
    case STORE_ERR_FORMAT: return "robot: the policy's format is refused (magic, version, sizes "
                                  "or offsets)";
    case STORE_ERR_FLASH: return "robot: a flash page write failed";
    case STORE_ERR_POL_CRC: return "robot: the policy's own CRC-32 does not match its bytes";
    case STORE_ERR_LIMIT: return "robot: a policy count over the evaluator's limits";
    case PROTO_ST_NO_POLICY: return "robot: no live policy";
    case PROTO_ST_BAD_MODE: return "robot: bad mode, or a command the mode does not take";
    default: return "unknown status";
    }
}
