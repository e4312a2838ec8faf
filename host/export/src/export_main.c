/* drl-export: quantises a float policy (.qtab) into a fixed-point policy (.pol) for the robot
 * and reports how far the robot's greedy choices and Q values are from the float policy's. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "export/polx.h"
#include "fw/qeval.h"
#include "rl/status.h"

static void usage(void)
{
    fprintf(stderr,
            "usage: drl-export [options] IN.qtab OUT.pol\n"
            "       drl-export --c-source OUT.c IN.pol   (bake an existing policy)\n"
            "  --states FILE   also compare on logged states (one state per line, ndims numbers)\n"
            "  --grid N        dense comparison grid with N points per dimension (default 9)\n"
            "  --random N      also compare on N random states (default 0)\n"
            "  --gmin G        skip cores whose activation is below G (0..1, default 0)\n"
            "  --drive none|vw|va[:V:W:WMAX]  wheel mapping for greedy mode (default by problem)\n"
            "  --c-source OUT.c  also write a C file that bakes the policy into slot 0\n"
            "  --min-agree P   exit 3 if grid agreement is below P percent\n");
}

static long read_states(const char *path, int nd, float **out)
{
    FILE *f = fopen(path, "r");
    *out = NULL;
    if (!f)
        return -1;
    long cap = 1024, n = 0;
    float *s = malloc((size_t)cap * (size_t)nd * sizeof(float));
    char line[1024];
    while (s && fgets(line, sizeof line, f)) {
        char *p = line, *end;
        float x[8];
        int k = 0;
        while (k < nd) {
            double v = strtod(p, &end);
            if (end == p)
                break;
            x[k++] = (float)v;
            p = end;
            while (*p == ',' || *p == ' ' || *p == '\t')
                p++;
        }
        if (k != nd)
            continue; /* blank lines, comments, headers */
        if (n == cap) {
            cap *= 2;
            float *ns = realloc(s, (size_t)cap * (size_t)nd * sizeof(float));
            if (!ns)
                break;
            s = ns;
        }
        memcpy(s + n * nd, x, (size_t)nd * sizeof(float));
        n++;
    }
    fclose(f);
    *out = s;
    return s ? n : -1;
}

static void report(const char *what, const qtab_t *q, const polx_report_t *r)
{
    long ok = r->states - r->nofeature;
    printf("%s: %ld states", what, r->states);
    for (int i = 0; i < q->nagents; i++)
        printf(", agent %s %.3f %%", q->agent[i].name, ok ? 100.0 * r->agree[i] / ok : 0.0);
    printf(", all agents %.3f %%; Q error max %.2f LSB mean %.3f LSB (max %.2e of max|w|)",
           ok ? 100.0 * r->agree_all / ok : 0.0, r->max_err_lsb, r->mean_err_lsb, r->max_err_rel);
    if (r->nofeature)
        printf("; %ld states outside every core", r->nofeature);
    printf("; certified fast path (qeval_eval_fast, the robot's): %.1f feature reads per state, "
           "second stage %.3f %%, %ld decisions differing from qeval_eval\n", r->fast_features,
           ok ? 100.0 * r->fast_fallback / ok : 0.0, r->fast_mismatch);
}

int main(int argc, char **argv)
{
    const char *states_path = NULL, *csrc = NULL, *drive = NULL, *in = NULL, *outp = NULL;
    int per_dim = 9;
    long nrandom = 0;
    double gmin = 0, min_agree = -1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--states") && i + 1 < argc)
            states_path = argv[++i];
        else if (!strcmp(a, "--grid") && i + 1 < argc)
            per_dim = atoi(argv[++i]);
        else if (!strcmp(a, "--random") && i + 1 < argc)
            nrandom = atol(argv[++i]);
        else if (!strcmp(a, "--gmin") && i + 1 < argc)
            gmin = atof(argv[++i]);
        else if (!strcmp(a, "--drive") && i + 1 < argc)
            drive = argv[++i];
        else if (!strcmp(a, "--c-source") && i + 1 < argc)
            csrc = argv[++i];
        else if (!strcmp(a, "--min-agree") && i + 1 < argc)
            min_agree = atof(argv[++i]);
        else if (a[0] == '-') {
            usage();
            return 2;
        } else if (!in)
            in = a;
        else if (!outp)
            outp = a;
        else {
            usage();
            return 2;
        }
    }
    if (!in || (!outp && !csrc) || per_dim < 1 || gmin < 0 || gmin >= 1) {
        usage();
        return 2;
    }
    {
        /* A .pol input: nothing to quantise, only checked and written out (make flash-isp). */
        uint8_t *raw;
        size_t rawlen;
        if (polx_read_file(in, &raw, &rawlen) == RL_OK && rawlen >= 4 && !memcmp(raw, "DPOL", 4)) {
            qeval_policy_t p;
            int bad = qeval_open(&p, FW_ADDR_OF(raw), (uint32_t)rawlen) != QEVAL_OK;
            if (bad)
                fprintf(stderr, "drl-export: %s: not a valid policy\n", in);
            else if ((csrc && polx_write_c(csrc, raw, rawlen)) ||
                     (outp && polx_write_file(outp, raw, rawlen)))
                bad = 1;
            free(raw);
            return bad;
        }
        free(raw);
    }
    qtab_t q;
    int st = qtab_load(in, &q);
    if (st) {
        fprintf(stderr, "drl-export: %s: %s\n", in, rl_status_str(st));
        return 1;
    }
    polx_opts_t o;
    polx_default_opts(&o, &q);
    o.gmin = (uint16_t)(gmin * 65536.0);
    if (drive) {
        double wmax = o.drive_w_max;
        if (!strncmp(drive, "none", 4))
            o.drive = 0;
        else if (!strncmp(drive, "vw", 2) || !strncmp(drive, "va", 2)) {
            o.drive = drive[1] == 'w' ? 1 : 2;
            if (drive[2] == ':' && sscanf(drive + 3, "%d:%d:%lf", &o.drive_v, &o.drive_w, &wmax) < 2) {
                fprintf(stderr, "drl-export: bad --drive %s\n", drive);
                return 2;
            }
            o.drive_w_max = wmax;
        } else {
            fprintf(stderr, "drl-export: bad --drive %s\n", drive);
            return 2;
        }
    }
    uint8_t *pol;
    size_t len;
    st = polx_build(&q, &o, &pol, &len);
    if (st) {
        fprintf(stderr, "drl-export: %s: cannot quantise: %s\n", in, rl_status_str(st));
        qtab_free(&q);
        return 1;
    }
    printf("policy %s/%s: %d dims, %d features, %d agents, %zu bytes, gmin %u/65536\n", q.problem,
           q.scheme, q.grid.ndims, q.grid.nfeatures, q.nagents, len, o.gmin);
    int rc = 0;
    float *s;
    long n = polx_grid_states(&q, per_dim, &s);
    polx_report_t r;
    polx_compare(&q, pol, len, s, n, &r);
    free(s);
    report("grid", &q, &r);
    long ok = r.states - r.nofeature;
    if (min_agree >= 0 && ok && 100.0 * r.agree_all / ok < min_agree)
        rc = 3;
    if (nrandom > 0) {
        n = polx_random_states(&q, nrandom, 1, &s);
        polx_compare(&q, pol, len, s, n, &r);
        free(s);
        report("random", &q, &r);
    }
    if (states_path) {
        n = read_states(states_path, q.grid.ndims, &s);
        if (n < 0) {
            fprintf(stderr, "drl-export: cannot read %s\n", states_path);
            rc = 1;
        } else {
            polx_compare(&q, pol, len, s, n, &r);
            report("states", &q, &r);
        }
        free(s);
    }
    if (outp && polx_write_file(outp, pol, len)) {
        fprintf(stderr, "drl-export: cannot write %s\n", outp);
        rc = 1;
    }
    if (csrc && polx_write_c(csrc, pol, len)) {
        fprintf(stderr, "drl-export: cannot write %s\n", csrc);
        rc = 1;
    }
    free(pol);
    qtab_free(&q);
    return rc;
}
