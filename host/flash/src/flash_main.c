/* drl-flash: uploads a fixed-point policy (.pol) to the robot over its serial protocol and
 * checks that the robot now runs it.
 *   drl-flash --port DEV [--info] [--mode direct|greedy] [--timeout MS] [POLICY.pol]
 * Test hooks (they make an upload fail on purpose): --stop-after BYTES, --corrupt-at BYTE.
 * --bench N [--bench-states FILE]: after the upload, N STATE frames (random, or spread over the
 * logged states in FILE); prints cycles per decision. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flash/link.h"
#include "fw/qeval.h"

static int read_file(const char *path, uint8_t **buf, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    *buf = n > 0 ? malloc((size_t)n) : NULL;
    int ok = *buf && fread(*buf, 1, (size_t)n, f) == (size_t)n;
    fclose(f);
    *len = (size_t)n;
    return ok ? 0 : -1;
}

static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* --bench N: N random states inside the policy's grid box (first to last centre per
 * dimension), or with --bench-states FILE N states spread evenly over the file's (one per
 * line, ndims numbers: tools/drl_states.py), as STATE frames; reports the robot's cycles per
 * decision and whether each answer equals the host build of the evaluator. */
static float *read_states(const char *path, int ndims, long *count)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return NULL;
    size_t cap = 1024, n = 0;
    float *v = malloc(cap * sizeof *v);
    double x;
    while (v && fscanf(f, "%lf", &x) == 1) {
        if (n == cap) {
            float *nv = realloc(v, 2 * cap * sizeof *v);
            if (!nv) {
                free(v);
                v = NULL;
                break;
            }
            v = nv;
            cap *= 2;
        }
        v[n++] = (float)x;
    }
    int bad = v && (!feof(f) || n == 0 || n % (size_t)ndims);
    fclose(f);
    if (!v || bad) {
        free(v);
        return NULL;
    }
    *count = (long)(n / (size_t)ndims);
    return v;
}

static int bench(link_t *l, const uint8_t *pol, size_t len, long n, const char *states_path)
{
    qeval_policy_t p;
    if (qeval_open(&p, FW_ADDR_OF(pol), (uint32_t)len) != QEVAL_OK) {
        fprintf(stderr, "drl-flash: --bench: not a valid policy\n");
        return 1;
    }
    float *states = NULL;
    long nstates = 0;
    if (states_path && !(states = read_states(states_path, p.ndims, &nstates))) {
        fprintf(stderr, "drl-flash: --bench-states %s: not a file of %d numbers per line\n",
                states_path, p.ndims);
        return 1;
    }
    static qeval_work_t w;
    uint64_t seed = 1;
    double sum = 0, feat = 0;
    uint32_t mx = 0, mn = UINT32_MAX;
    long same = 0, ok = 0;
    for (long i = 0; i < n; i++) {
        float x[POL_MAX_DIMS];
        uint32_t bits[POL_MAX_DIMS];
        for (int d = 0; d < p.ndims && states; d++)
            x[d] = states[(size_t)(i * nstates / n) * (size_t)p.ndims + (size_t)d];
        for (int d = 0; d < p.ndims && !states; d++) {
            double lo = (int32_t)FW_RD32(p.dim[d].centre);
            double hi = (int32_t)FW_RD32(p.dim[d].centre + 4u * (p.dim[d].ncores - 1u));
            double u = (double)(rng_next(&seed) >> 11) * 0x1.0p-53;
            x[d] = (float)((lo + (hi - lo) * u) / (double)(1ll << p.dim[d].xshift));
        }
        memcpy(bits, x, sizeof(float) * p.ndims);
        proto_action_t a;
        if (link_state(l, x, p.ndims, &a) != LINK_OK || a.status != 0)
            continue;
        ok++;
        qeval_result_t r;
        if (qeval_decide(&p, bits, p.ndims, &w, &r) == QEVAL_OK &&
            !memcmp(r.action, a.action, p.nagents) && a.nfeat_used == w.nfeat_used)
            same++;
        sum += a.cycles;
        feat += a.nfeat_used;
        if (a.cycles > mx)
            mx = a.cycles;
        if (a.cycles < mn)
            mn = a.cycles;
    }
    const char *kind = states ? "logged" : "random";
    free(states);
    printf("bench: %ld %s states, cycles per decision mean %.0f min %u max %u (%.2f ms at "
           "14.7456 MHz), features used mean %.1f, equal to host evaluator %ld / %ld\n",
           ok, kind, ok ? sum / ok : 0.0, ok ? mn : 0, mx,
           ok ? sum / ok / 14745.6 : 0.0, ok ? feat / ok : 0.0, same, ok);
    return ok == n && same == ok ? 0 : 1;
}

static void print_info(const proto_info_t *i)
{
    printf("robot: firmware %u.%u board %u mode %s, slot capacity %u bytes\n", i->fw_major,
           i->fw_minor, i->board, i->mode ? "greedy" : "direct", (unsigned)i->slot_capacity);
    if (i->live_slot == 0xFF) {
        printf("policy: none\n");
        return;
    }
    printf("policy: slot %u seq %u, %s/%s, %u bytes, crc %08x, %u dims, %u features, agents",
           i->live_slot, (unsigned)i->seq, i->problem, i->scheme, (unsigned)i->pol_bytes,
           (unsigned)i->pol_crc, i->ndims, i->nfeatures);
    for (int k = 0; k < i->nagents && k < 4; k++)
        printf(" %u", i->nactions[k]);
    printf(" actions\n");
}

int main(int argc, char **argv)
{
    const char *port = NULL, *policy = NULL, *mode = NULL;
    int info_only = 0, timeout = 2000;
    long nbench = 0;
    const char *bench_states = NULL;
    link_upload_opts_t o = {.stop_after = -1, .corrupt_at = -1, .verbose = 1};
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--port") && i + 1 < argc)
            port = argv[++i];
        else if (!strcmp(argv[i], "--info"))
            info_only = 1;
        else if (!strcmp(argv[i], "--mode") && i + 1 < argc)
            mode = argv[++i];
        else if (!strcmp(argv[i], "--timeout") && i + 1 < argc)
            timeout = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--stop-after") && i + 1 < argc)
            o.stop_after = atol(argv[++i]);
        else if (!strcmp(argv[i], "--corrupt-at") && i + 1 < argc)
            o.corrupt_at = atol(argv[++i]);
        else if (!strcmp(argv[i], "--bench") && i + 1 < argc)
            nbench = atol(argv[++i]);
        else if (!strcmp(argv[i], "--bench-states") && i + 1 < argc)
            bench_states = argv[++i];
        else if (!strcmp(argv[i], "--quiet"))
            o.verbose = 0;
        else if (argv[i][0] != '-' && !policy)
            policy = argv[i];
        else {
            fprintf(stderr, "usage: drl-flash --port DEV [--info] [--mode direct|greedy] "
                            "[--timeout MS] [--bench N [--bench-states FILE]] [POLICY.pol]\n");
            return 2;
        }
    }
    if (!port || (!policy && !info_only && !mode)) {
        fprintf(stderr, "drl-flash: need --port and a policy (or --info / --mode)\n");
        return 2;
    }
    link_t l;
    if (link_open(&l, port)) {
        perror(port);
        return 1;
    }
    l.timeout_ms = timeout;
    int rc = 0;
    if (policy) {
        uint8_t *pol;
        size_t len;
        if (read_file(policy, &pol, &len) || len < 8) {
            fprintf(stderr, "drl-flash: cannot read %s\n", policy);
            return 1;
        }
        int robot;
        int st = link_upload(&l, pol, len, &o, &robot);
        if (st == LINK_OK && nbench > 0 && o.stop_after < 0 && bench(&l, pol, len, nbench, bench_states))
            rc = 1;
        free(pol);
        if (o.stop_after >= 0 && st == LINK_OK) {
            printf("upload stopped after %ld bytes (test hook)\n", o.stop_after);
        } else if (st) {
            fprintf(stderr, "drl-flash: upload failed: status %d (robot %d)\n", st, robot);
            rc = 1;
        } else {
            printf("uploaded and verified %s\n", policy);
        }
    }
    if (mode) {
        int st = link_mode(&l, strcmp(mode, "greedy") ? PROTO_MODE_DIRECT : PROTO_MODE_GREEDY);
        if (st) {
            fprintf(stderr, "drl-flash: mode: status %d\n", st);
            rc = 1;
        }
    }
    proto_info_t info;
    int st = link_info(&l, &info);
    if (st) {
        fprintf(stderr, "drl-flash: no answer to INFO (status %d)\n", st);
        rc = 1;
    } else {
        print_info(&info);
    }
    link_close(&l);
    return rc;
}
