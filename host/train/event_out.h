/* Writing LCM messages to a log file with chosen timestamps (the eventlog API, not a live LCM
 * instance): the caller decides what time each record carries (drl-train: the wall-clock time
 * it was produced; drl-eval: its simulated step time). Shared by drl-train and drl-eval. */
#ifndef TRAIN_EVENT_OUT_H
#define TRAIN_EVENT_OUT_H

#include <lcm/eventlog.h>
#include <stdint.h>

typedef struct {
    lcm_eventlog_t *ev;
    uint8_t *buf;
    int cap;
} event_out_t;

/* An lcm-gen encoder: encode(buf, offset, maxlen, msg) -> bytes written or negative. */
typedef int (*event_encode_t)(void *buf, int offset, int maxlen, const void *msg);

/* Opens path for writing (replacing it). Returns 0, or -1 with errno set. */
int event_out_open(event_out_t *out, const char *path);
/* The same with append_after < 0; with append_after >= 0, appends to the existing log at path
 * (created if missing), which holds that many events: the new ones are numbered on from there
 * (a resumed training). */
int event_out_open_mode(event_out_t *out, const char *path, long append_after);

/* Encodes msg (size bytes, from the type's encoded_size) and writes it on channel with the
 * given timestamp. Returns 0, or -1 with errno set. */
int event_out_write(event_out_t *out, const char *channel, int64_t utime, int size,
                    event_encode_t encode, const void *msg);

/* Flushes to the file. Returns 0 or -1. */
int event_out_flush(event_out_t *out);

/* Closes the log: an earlier write error, the last flush or fsync failing returns -1 with
 * errno (ENOSPC, EFBIG, ...); the log is closed and out cleared whatever happens. */
int event_out_close(event_out_t *out);

#endif
