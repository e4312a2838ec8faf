#include "event_out.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int event_out_open(event_out_t *out, const char *path)
{
    memset(out, 0, sizeof *out);
    errno = 0;
    out->ev = lcm_eventlog_create(path, "w");
    if (!out->ev) {
        if (!errno)
            errno = EIO;
        return -1;
    }
    return 0;
}

int event_out_write(event_out_t *out, const char *channel, int64_t utime, int size,
                    event_encode_t encode, const void *msg)
{
    if (size > out->cap) {
        uint8_t *p = realloc(out->buf, (size_t)size);
        if (!p)
            return -1;
        out->buf = p;
        out->cap = size;
    }
    if (encode(out->buf, 0, size, msg) != size) {
        errno = EINVAL;
        return -1;
    }
    lcm_eventlog_event_t e;
    memset(&e, 0, sizeof e);
    e.timestamp = utime;
    e.channellen = (int32_t)strlen(channel);
    e.channel = (char *)channel;
    e.datalen = size;
    e.data = out->buf;
    return lcm_eventlog_write_event(out->ev, &e) == 0 ? 0 : -1;
}

int event_out_flush(event_out_t *out) { return fflush(out->ev->f) == 0 ? 0 : -1; }

void event_out_close(event_out_t *out)
{
    if (out->ev)
        lcm_eventlog_destroy(out->ev);
    free(out->buf);
    memset(out, 0, sizeof *out);
}
