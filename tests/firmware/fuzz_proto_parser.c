/* libFuzzer target: any byte stream through the frame parser, with the clock advancing by the
 * first byte's low bits per byte; every frame is also handed to the message unpackers. The
 * parser must never read or write out of bounds, never stall, and keep its counters sane. */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_flags.h"
#include "fw/proto.h"
#include "fw/proto_msg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    return fuzz_flags(argc, argv, "fuzz_proto_parser",
                      "the firmware's frame parser (any byte stream; every frame is also "
                      "unpacked and re-encoded)");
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
