/* libFuzzer target: any byte stream through the frame parser, with the clock advancing by the
 * first byte's low bits per byte; every frame is also handed to the message unpackers. The
 * parser must never read or write out of bounds, never stall, and keep its counters sane. */
#include <ctype.h>
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fw/proto.h"
#include "fw/proto_msg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

static void usage(FILE *f)
{
    fprintf(f,
            "usage: fuzz_proto_parser [-FLAG=VALUE ...] [CORPUS_DIR ...]\n"
            "\n"
            "libFuzzer run of the firmware's frame parser (any byte stream; every frame is also\n"
            "unpacked and re-encoded). Without -max_total_time or -runs it fuzzes until stopped.\n"
            "libFuzzer's flags take one dash; the ones used here (whole non-negative integers):\n"
            "  -max_total_time=S   stop after S seconds (0: no limit)\n"
            "  -runs=N             stop after N inputs (-1: no limit)\n"
            "  -max_len=N          longest input in bytes\n"
            "  -seed=N             random seed (0: from the clock)\n"
            "  -timeout=S          one input's time limit\n"
            "  -print_final_stats=0|1\n"
            "  -help=1             every libFuzzer flag\n"
            "  -h, --help          this text\n"
            "`make fuzz [FUZZ_TIME=300]` runs it with a corpus in build/fuzz/corpus.\n");
}

/* A whole integer, >= lo, without trailing characters. */
static int strict_int(const char *s, long lo)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    return *s && !isspace((unsigned char)*s) && !*end && errno != ERANGE && v >= lo;
}

/* Called by libFuzzer before it reads its flags: the conventional --help, and strict values
 * for the numeric flags above (libFuzzer itself reads "-max_total_time=abc" as 0, forever). */
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    static const struct {
        const char *name;
        long lo;
    } numeric[] = {{"max_total_time", 0}, {"runs", -1}, {"max_len", 0}, {"seed", 0},
                   {"timeout", 0}, {"print_final_stats", 0}, {"jobs", 0}, {"workers", 0},
                   {"rss_limit_mb", 0}};
    for (int i = 1; i < *argc; i++) {
        const char *a = (*argv)[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            exit(0);
        }
        if (!strncmp(a, "--", 2)) {
            fprintf(stderr, "fuzz_proto_parser: unknown option %s (libFuzzer flags take one "
                            "dash, -name=value)\n", a);
            usage(stderr);
            exit(2);
        }
        if (a[0] != '-')
            continue;
        for (size_t k = 0; k < sizeof numeric / sizeof numeric[0]; k++) {
            size_t n = strlen(numeric[k].name);
            if (strncmp(a + 1, numeric[k].name, n) || a[1 + n] != '=')
                continue;
            if (!strict_int(a + 2 + n, numeric[k].lo)) {
                fprintf(stderr, "fuzz_proto_parser: -%s=%s: wants a whole integer >= %ld\n",
                        numeric[k].name, a + 2 + n, numeric[k].lo);
                exit(2);
            }
        }
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    proto_parser_t p;
    proto_parser_init(&p);
    uint32_t now = 0;
    uint8_t step = size ? (uint8_t)(data[0] & 0x3F) : 1;
    unsigned frames = 0;
    for (size_t i = 0; i < size; i++) {
        now += step;
        proto_event_t ev = proto_parser_feed(&p, data[i], now);
        if (ev == PROTO_EV_FRAME) {
            frames++;
            if (p.len > PROTO_MAX_PAYLOAD)
                abort();
            proto_action_t a;
            proto_info_t inf;
            proto_telemetry_t t;
            uint32_t bits[PROTO_MAX_STATE];
            uint8_t n;
            proto_action_unpack(p.payload, p.len, &a);
            proto_info_unpack(p.payload, p.len, &inf);
            proto_telemetry_unpack(p.payload, p.len, &t);
            proto_state_unpack(p.payload, p.len, bits, &n);
            if (n > PROTO_MAX_STATE)
                abort();
            /* a frame re-encoded must parse back to itself */
            uint8_t f[PROTO_MAX_FRAME];
            int k = proto_frame_encode(f, sizeof f, p.type, p.seq, p.payload, p.len);
            proto_parser_t q;
            proto_parser_init(&q);
            int got = 0;
            for (int j = 0; j < k; j++)
                got |= proto_parser_feed(&q, f[j], 0) == PROTO_EV_FRAME;
            if (!got)
                abort();
        } else if (ev == PROTO_EV_ASCII) {
            if (p.ascii_len > PROTO_MAX_ASCII)
                abort();
        }
    }
    /* after a long enough silence the parser is idle again */
    proto_parser_tick(&p, now + PROTO_TIMEOUT_MS + 1);
    if (proto_parser_busy(&p))
        abort();
    if (p.cnt.frames < (frames > 0xFFFF ? 0xFFFF : frames))
        abort();
    return 0;
}
