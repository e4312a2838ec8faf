/* Test helper: prints an LCM log of drl-train one event a line, "NUM CHANNEL HEX" with the
 * record re-encoded less what is measured (every utime, a run record's wall_s; the event
 * stamps are left out), so two trainings' logs compare with diff. A record that does not
 * decode is printed as "NUM CHANNEL undecodable". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/eventlog.h>

#include "drl_episode_t.h"
#include "drl_run_t.h"

static void hex(const unsigned char *p, int n)
{
    for (int i = 0; i < n; i++)
        printf("%02x", p[i]);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: log_records LOG\n");
        return 2;
    }
    lcm_eventlog_t *log = lcm_eventlog_create(argv[1], "r");
    if (!log) {
        perror(argv[1]);
        return 1;
    }
    lcm_eventlog_event_t *ev;
    unsigned char buf[1 << 16];
    while ((ev = lcm_eventlog_read_next_event(log))) {
        printf("%lld %s ", (long long)ev->eventnum, ev->channel);
        int n = -1;
        if (!strcmp(ev->channel, "DRL_EPISODE")) {
            drl_episode_t m;
            if (drl_episode_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
                m.utime = 0;
                n = drl_episode_t_encode(buf, 0, sizeof buf, &m);
                drl_episode_t_decode_cleanup(&m);
            }
        } else if (!strcmp(ev->channel, "DRL_RUN")) {
            drl_run_t m;
            if (drl_run_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
                m.utime = 0;
                m.wall_s = 0.0;
                n = drl_run_t_encode(buf, 0, sizeof buf, &m);
                drl_run_t_decode_cleanup(&m);
            }
        } else {
            n = ev->datalen < (int)sizeof buf ? ev->datalen : (int)sizeof buf;
            memcpy(buf, ev->data, (size_t)n);
        }
        if (n < 0)
            printf("undecodable");
        else
            hex(buf, n);
        printf("\n");
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(log);
    return 0;
}
