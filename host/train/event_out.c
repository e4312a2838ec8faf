#include "event_out.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/io.h"

int event_out_open(event_out_t *out, const char *path) { return event_out_open_mode(out, path, -1); }

int event_out_open_mode(event_out_t *out, const char *path, long append_after)
{
    memset(out, 0, sizeof *out);
    errno = 0;
    out->ev = lcm_eventlog_create(path, append_after >= 0 ? "a" : "w");
    if (!out->ev) {
        if (!errno)
            errno = EIO;
        return -1;
    }
    /* The events appended go on numbering after the ones kept, as if never interrupted. */
    if (append_after > 0)
        out->ev->eventcount = append_after;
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

int event_out_flush(event_out_t *out)
{
    if (ferror(out->ev->f)) {
        if (!errno)
            errno = EIO;
        return -1;
    }
    return fflush(out->ev->f) == 0 ? 0 : -1;
}

int event_out_close(event_out_t *out)
{
    int rc = 0, e = 0;
    if (out->ev) {
        /* lcm_eventlog_destroy's fclose is not checked by LCM: everything that can fail
         * (an earlier write, the last flush, fsync) is checked here first. */
        if (io_sync(out->ev->f) != 0) {
            rc = -1;
            e = errno;
        }
        lcm_eventlog_destroy(out->ev);
    }
    free(out->buf);
    memset(out, 0, sizeof *out);
    errno = e;
    return rc;
}
