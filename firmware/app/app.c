#include "fw/app.h"

#include <string.h>

#include "fw/hal.h"

static int32_t clamp32(int32_t x, int32_t lim)
{
    return x > lim ? lim : (x < -lim ? -lim : x);
}

/* n / d rounded to the nearest integer, halves away from zero (d > 0, |n| < 2^31 - d). */
static int32_t div_round(int32_t n, int32_t d)
{
    return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

/* Scaling: |v -+ dv| < 2^23 (q16.16, both clamped to 2^22 with dv <= 0.035 v), times
 * units/4 <= 250 stays below 2^31; dividing by 2^14 instead of 2^16 takes the 4 back. */
_Static_assert(APP_UNITS_PER_MPS % 4 == 0 && APP_UNITS_PER_MPS <= 1000,
               "wheel scaling would overflow int32");

void app_wheels_from_vw(int32_t v_q16, int32_t w_q16, int16_t *left, int16_t *right)
{
    int32_t v = clamp32(v_q16, 1l << 22);
    int32_t w = clamp32(w_q16, 1l << 22);
    int32_t dv = (w * APP_HALF_BASE_MM) / 1000; /* q16.16 m/s at the wheel: |.| < 2^28 */
    /* Round to the nearest unit: truncating before the scale (as this once did) turned slow
     * turns in place, below about 6.4 deg/s, into wheels 0 0. */
    int32_t l = div_round((v - dv) * (APP_UNITS_PER_MPS / 4), 16384);
    int32_t r = div_round((v + dv) * (APP_UNITS_PER_MPS / 4), 16384);
    *left = (int16_t)clamp32(l, HAL_WHEEL_MAX);
    *right = (int16_t)clamp32(r, HAL_WHEEL_MAX);
}

static void set_wheels(app_t *a, int16_t l, int16_t r)
{
    if (l > HAL_WHEEL_MAX) l = HAL_WHEEL_MAX;
    if (l < -HAL_WHEEL_MAX) l = -HAL_WHEEL_MAX;
    if (r > HAL_WHEEL_MAX) r = HAL_WHEEL_MAX;
    if (r < -HAL_WHEEL_MAX) r = -HAL_WHEEL_MAX;
    a->wheel[0] = l;
    a->wheel[1] = r;
    hal_wheels_set(l, r);
}

static void send_frame(app_t *a, uint8_t type, uint8_t seq, uint8_t len)
{
    int n = proto_frame_encode(a->tx, sizeof a->tx, type, seq, a->reply, len);
    if (n > 0)
        hal_uart_write(a->tx, (uint16_t)n);
}

static void send_status(app_t *a, uint8_t type, uint8_t seq, int8_t status)
{
    a->reply[0] = (uint8_t)status;
    send_frame(a, type | PROTO_T_REPLY, seq, 1);
}

static void send_text(const char *s)
{
    hal_uart_write((const uint8_t *)s, (uint16_t)strlen(s));
}

void app_init(app_t *a)
{
    memset(a, 0, sizeof *a);
    proto_parser_init(&a->rx);
    store_init(&a->store);
    a->mode = PROTO_MODE_DIRECT;
    a->last_cmd_ms = hal_millis();
    hal_wheels_set(0, 0);
}

static void do_info(app_t *a, uint8_t seq)
{
    proto_info_t m;
    memset(&m, 0, sizeof m);
    const qeval_policy_t *p = store_policy(&a->store);
    m.fw_major = FW_VERSION_MAJOR;
    m.fw_minor = FW_VERSION_MINOR;
    m.board = hal_board_id();
    m.mode = a->mode;
    m.live_slot = p ? (uint8_t)a->store.live : 0xFF;
    m.slot_capacity = store_capacity();
    if (p) {
        m.seq = a->store.seq;
        m.pol_bytes = p->total;
        m.pol_crc = p->crc;
        for (uint8_t i = 0; i < 16; i++) {
            m.problem[i] = (char)FW_RD8(p->base + POL_OFF_PROBLEM + i);
            m.scheme[i] = (char)FW_RD8(p->base + POL_OFF_SCHEME + i);
        }
        m.ndims = p->ndims;
        m.nagents = p->nagents;
        m.ncmd = p->ncmd;
        m.flags = p->flags;
        m.nfeatures = p->nfeatures;
        for (uint8_t i = 0; i < p->nagents; i++)
            m.nactions[i] = p->agent[i].nactions;
        m.grid_crc = qeval_signature(p);
    }
    send_frame(a, PROTO_T_INFO | PROTO_T_REPLY, seq, proto_info_pack(a->reply, &m));
}

static void drive(app_t *a, const qeval_policy_t *p, const qeval_result_t *r)
{
    int16_t l, rr;
    if (p->drive == POL_DRIVE_VW) {
        app_wheels_from_vw(r->cmd[p->drive_v], r->cmd[p->drive_w], &l, &rr);
    } else if (p->drive == POL_DRIVE_VA) {
        a->w_int = clamp32(a->w_int + r->cmd[p->drive_w], p->drive_w_max);
        app_wheels_from_vw(r->cmd[p->drive_v], a->w_int, &l, &rr);
    } else {
        return;
    }
    set_wheels(a, l, rr);
}

static void do_state(app_t *a, uint8_t seq)
{
    proto_action_t m;
    memset(&m, 0, sizeof m);
    uint32_t bits[PROTO_MAX_STATE];
    uint8_t n;
    const qeval_policy_t *p = store_policy(&a->store);
    int st = proto_state_unpack(a->rx.payload, a->rx.len, bits, &n);
    if (st == PROTO_OK && !p)
        st = PROTO_ST_NO_POLICY;
    if (st == PROTO_OK) {
        qeval_result_t r;
        hal_cycles_start();
        st = qeval_decide(p, bits, n, &a->work, &r);
        a->last_cycles = hal_cycles_stop();
        m.cycles = a->last_cycles;
        a->decisions++;
        if (st == QEVAL_OK) {
            m.nagents = p->nagents;
            m.ncmd = p->ncmd;
            memcpy(m.action, r.action, 4);
            memcpy(m.cmd, r.cmd, sizeof m.cmd);
            m.nfeat_used = a->work.nfeat_used;
            if (a->mode == PROTO_MODE_GREEDY) {
                drive(a, p, &r);
                a->last_cmd_ms = hal_millis();
                a->stopped_by_watchdog = 0;
            }
        }
    }
    m.status = (int8_t)st;
    m.wheel[0] = a->wheel[0];
    m.wheel[1] = a->wheel[1];
    send_frame(a, PROTO_T_STATE | PROTO_T_REPLY, seq, proto_action_pack(a->reply, &m));
}

static void do_telemetry(app_t *a, uint8_t seq)
{
    proto_telemetry_t m;
    memset(&m, 0, sizeof m);
    m.mode = a->mode;
    m.wheels_stopped_by_watchdog = a->stopped_by_watchdog;
    m.uptime_ms = hal_millis();
    m.wheel[0] = a->wheel[0];
    m.wheel[1] = a->wheel[1];
    m.decisions = a->decisions;
    m.last_cycles = a->last_cycles;
    m.watchdog_trips = a->watchdog_trips;
    m.unknown = a->unknown;
    m.rx = a->rx.cnt;
    send_frame(a, PROTO_T_TELEMETRY | PROTO_T_REPLY, seq, proto_telemetry_pack(a->reply, &m));
}

static void do_frame(app_t *a)
{
    const uint8_t *b = a->rx.payload;
    uint8_t len = a->rx.len, type = a->rx.type, seq = a->rx.seq;
    int st;
    switch (type) {
    case PROTO_T_INFO:
        do_info(a, seq);
        return;
    case PROTO_T_MODE:
        if (len < 1 || b[0] > PROTO_MODE_GREEDY) {
            send_status(a, type, seq, PROTO_ST_BAD_MODE);
            return;
        }
        a->mode = b[0];
        a->w_int = 0;
        a->reply[0] = 0;
        a->reply[1] = a->mode;
        send_frame(a, type | PROTO_T_REPLY, seq, 2);
        return;
    case PROTO_T_STATE:
        do_state(a, seq);
        return;
    case PROTO_T_WHEELS:
        if (len < 4)
            break;
        if (a->mode == PROTO_MODE_DIRECT) {
            set_wheels(a, (int16_t)proto_get_u16(b), (int16_t)proto_get_u16(b + 2));
            a->last_cmd_ms = hal_millis();
            a->stopped_by_watchdog = 0;
            send_status(a, type, seq, PROTO_ST_OK);
        } else {
            send_status(a, type, seq, PROTO_ST_BAD_MODE);
        }
        return;
    case PROTO_T_STOP:
        set_wheels(a, 0, 0);
        send_status(a, type, seq, PROTO_ST_OK);
        return;
    case PROTO_T_UP_BEGIN:
        if (len < 8)
            break;
        set_wheels(a, 0, 0); /* flash writes stall the CPU: never drive blind meanwhile */
        st = store_begin(&a->store, proto_get_u32(b), proto_get_u32(b + 4));
        a->reply[0] = (uint8_t)(int8_t)st;
        proto_put_u32(a->reply + 1, store_capacity());
        send_frame(a, type | PROTO_T_REPLY, seq, 5);
        return;
    case PROTO_T_UP_CHUNK:
        if (len < 5)
            break;
        st = store_chunk(&a->store, proto_get_u32(b), b + 4, (uint16_t)(len - 4u));
        a->reply[0] = (uint8_t)(int8_t)st;
        proto_put_u32(a->reply + 1, a->store.up_got);
        send_frame(a, type | PROTO_T_REPLY, seq, 5);
        return;
    case PROTO_T_UP_COMMIT:
        st = store_commit(&a->store);
        a->reply[0] = (uint8_t)(int8_t)st;
        a->reply[1] = (uint8_t)a->store.live;
        proto_put_u32(a->reply + 2, a->store.seq);
        send_frame(a, type | PROTO_T_REPLY, seq, 6);
        return;
    case PROTO_T_UP_ABORT:
        store_abort(&a->store);
        send_status(a, type, seq, PROTO_ST_OK);
        return;
    case PROTO_T_TELEMETRY:
        do_telemetry(a, seq);
        return;
    default:
        a->unknown++;
        a->reply[0] = (uint8_t)(int8_t)PROTO_ERR_TYPE;
        a->reply[1] = type;
        send_frame(a, PROTO_T_ERROR, seq, 2);
        return;
    }
    a->unknown++;
    a->reply[0] = (uint8_t)(int8_t)PROTO_ERR_SHORT;
    a->reply[1] = type;
    send_frame(a, PROTO_T_ERROR, seq, 2);
}

/* Parses a decimal int16 at *s (optional sign), advancing *s; 0 if there are no digits. */
static int parse_int(const char **s, int16_t *out)
{
    const char *p = *s;
    int neg = 0;
    int32_t v = 0;
    if (*p == '-' || *p == '+')
        neg = *p++ == '-';
    if (*p < '0' || *p > '9')
        return 0;
    while (*p >= '0' && *p <= '9') {
        if (v < 100000)
            v = v * 10 + (*p - '0');
        p++;
    }
    *out = (int16_t)clamp32(neg ? -v : v, HAL_WHEEL_MAX);
    *s = p;
    return 1;
}

static void do_ascii(app_t *a)
{
    const char *s = a->rx.ascii;
    int16_t l, r;
    switch (s[0]) {
    case '=':
        s++;
        if (parse_int(&s, &l) && *s++ == ',' && parse_int(&s, &r) && *s == '\0') {
            a->mode = PROTO_MODE_DIRECT;
            set_wheels(a, l, r);
            a->last_cmd_ms = hal_millis();
            a->stopped_by_watchdog = 0;
            return;
        }
        break;
    case 's':
        set_wheels(a, 0, 0);
        return;
    case '?':
        send_text(hal_board_id() == PROTO_BOARD_ATMEGA64 ? "<drl-fw 1.1 atmega64>"
                  : hal_board_id() == PROTO_BOARD_SIMAVR ? "<drl-fw 1.1 simavr>"
                                                          : "<drl-fw 1.1 host>");
        return;
    case 't':
        send_text("<test#03>");
        return;
    default:
        break;
    }
    a->unknown++;
}

void app_poll(app_t *a)
{
    int c;
    while ((c = hal_uart_getc()) >= 0) {
        proto_event_t ev = proto_parser_feed(&a->rx, (uint8_t)c, hal_millis());
        if (ev == PROTO_EV_FRAME)
            do_frame(a);
        else if (ev == PROTO_EV_ASCII)
            do_ascii(a);
    }
    uint32_t now = hal_millis();
    proto_parser_tick(&a->rx, now);
    if ((a->wheel[0] || a->wheel[1]) && (uint32_t)(now - a->last_cmd_ms) > APP_WATCHDOG_MS) {
        set_wheels(a, 0, 0);
        a->stopped_by_watchdog = 1;
        a->watchdog_trips++;
    }
    hal_idle();
}
