/* drl-export: quantises a float policy (.qtab) into a fixed-point policy (.pol) for the robot
 * and reports how far the robot's greedy choices and Q values are from the float policy's. */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/io.h"
#include "export/polx.h"
#include "fw/qeval.h"
#include "fw/store.h"
#include "cli/cli.h"
#include "sim/status.h"
#include "problem.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: drl-export [options] IN.qtab OUT.pol\n"
            "       drl-export --c-source OUT.c IN.pol   (bake an existing policy)\n"
            "Quantises a float policy into the robot's fixed-point format and reports how far the\n"
            "fixed-point greedy choices and Q values are from the float ones.\n"
            "  --states FILE   also compare on logged states (one state per line, ndims numbers)\n"
            "  --grid N        dense comparison grid with N points per dimension (1..1000,\n"
            "                  default 9; N^ndims at most 10 000 000 states)\n"
            "  --random N      also compare on N random states (0..100 000 000, default 0)\n"
            "  --gmin G        skip cores whose activation is below G (0..65535/65536, default 0)\n"
            "  --drive none|vw|va[:V:W:WMAX]  wheel mapping for greedy mode (default by problem)\n"
            "  --c-source OUT.c  also write a C file that bakes the policy into slot 0\n"
            "  --min-agree P   exit 3 if grid agreement is below P percent (0..100)\n"
            "  -h, --help      this text\n"
            "A robot slot takes %u bytes of policy; a larger policy is written all the same\n"
            "(for the host evaluator, drl-link --mode host) and drl-export says it does not fit.\n"
            "Exit status: 0 ok, 1 error, 2 usage error, 3 agreement below --min-agree.\n",
            STORE_ATMEGA64_POLICY_BYTES);
}

static void report(const char *what, const qtab_t *q, const polx_report_t *r)
{
    long ok = r->states - r->nofeature;
    printf("%s: %ld states", what, r->states);
    for (int i = 0; i < q->nagents; i++)
        printf(", agent %s %.3f %%", q->agent[i].name, ok ? 100.0 * r->agree[i] / ok : 0.0);
    printf(", all agents %.3f %%; Q error max %.2f LSB mean %.3f LSB (max %.2e of max|w|)",
           ok ? 100.0 * r->agree_all / ok : 0.0, r->max_err_lsb, r->mean_err_lsb, r->max_err_rel);
    if (r->differing)
        printf("; %ld agent decisions differ, %ld of them with the 16-bit weights alone "
               "(double-precision activations)", r->differing, r->differing_weights);
    if (r->nofeature)
        printf("; %ld states outside every core", r->nofeature);
    printf("; certified fast path (qeval_eval_fast, the robot's): %.1f feature reads per state, "
           "second stage %.3f %%, %ld decisions differing from qeval_eval\n", r->fast_features,
           ok ? 100.0 * r->fast_fallback / ok : 0.0, r->fast_mismatch);
}

int main(int argc, char **argv)
{
    io_init("drl-export");
    const char *states_path = NULL, *csrc = NULL, *drive = NULL, *in = NULL, *outp = NULL;
    int per_dim = 9;
    long nrandom = 0;
    double gmin = 0, min_agree = -1;
    static const struct option opts[] = {
        {"help", no_argument, 0, 'h'},          {"states", required_argument, 0, 's'},
        {"grid", required_argument, 0, 'g'},    {"random", required_argument, 0, 'r'},
        {"gmin", required_argument, 0, 'G'},    {"drive", required_argument, 0, 'd'},
        {"c-source", required_argument, 0, 'c'}, {"min-agree", required_argument, 0, 'a'},
        {0, 0, 0, 0}};
    const char *me = "drl-export";
    const char *quantise_opt = NULL; /* the last option that only applies to a .qtab input */
    int c;
    while ((c = cli_getopt_fn(me, usage, argc, argv, opts, NULL)) != -1) {
        int bad = 0;
        for (int k = 0; opts[k].name; k++)
            if (opts[k].val == c && c != 'c' && c != 'h')
                quantise_opt = opts[k].name;
        switch (c) {
        case 's': states_path = optarg; break;
        case 'g': bad = cli_int(me, "--grid", optarg, 1, 1000, &per_dim); break;
        case 'r': bad = cli_long(me, "--random", optarg, 0, 100000000L, &nrandom); break;
        case 'G': bad = cli_double(me, "--gmin", optarg, 0, 65535.0 / 65536.0, &gmin); break;
        case 'd': drive = optarg; break;
        case 'c': csrc = optarg; break;
        case 'a': bad = cli_double(me, "--min-agree", optarg, 0, 100, &min_agree); break;
        }
        if (bad)
            return 2;
    }
    if (optind < argc)
        in = argv[optind++];
    if (optind < argc)
        outp = argv[optind++];
    if (!in || (!outp && !csrc) || optind < argc) {
        usage(stderr);
        return 2;
    }
    if (states_path) {
        struct stat sst;
        if (stat(states_path, &sst) != 0 || !S_ISREG(sst.st_mode)) {
            fprintf(stderr, "drl-export: --states %s: not a readable file of states\n", states_path);
            return 2;
        }
    }
    /* No output may be one of the inputs (or the other output): the policy would be lost. */
    {
        const char *ins[] = {in, states_path}, *in_names[] = {"the input policy", "--states"};
        const char *outs[] = {outp, csrc}, *out_names[] = {"the output policy", "--c-source"};
        for (int o = 0; o < 2; o++)
            for (int i = 0; i < 2; i++)
                if (outs[o] && ins[i] && (!strcmp(outs[o], ins[i]) || io_same_file(outs[o], ins[i]))) {
                    fprintf(stderr, "drl-export: %s %s is %s: refused (it would be "
                            "overwritten)\n", out_names[o], outs[o], in_names[i]);
                    return 2;
                }
        if (outp && csrc && (!strcmp(outp, csrc) || io_same_file(outp, csrc))) {
            fprintf(stderr, "drl-export: --c-source %s is the output policy too: refused\n",
                    csrc);
            return 2;
        }
    }
    {
        struct stat ist;
        if (stat(in, &ist) == 0 && S_ISREG(ist.st_mode) && ist.st_size == 0) {
            fprintf(stderr, "drl-export: %s is empty (0 bytes): not a policy\n", in);
            return 1;
        }
    }
    {
        /* A .pol input: nothing to quantise, only checked and written out (make flash-isp). */
        uint8_t *raw;
        size_t rawlen;
        int rs = polx_read_file(in, &raw, &rawlen);
        if (rs != RL_OK) { /* a missing file, a folder, no permission: say which */
            fprintf(stderr, "drl-export: cannot read %s: %s\n", in,
                    rs == RL_ERR_NOMEM ? "out of memory" : strerror(errno));
            return 1;
        }
        if (rawlen >= 4 && !memcmp(raw, "DPOL", 4)) {
            free(raw);
            if (outp) {
                fprintf(stderr, "drl-export: %s is already a fixed-point policy (.pol): "
                        "drl-export quantises a float policy (.qtab); to bake a .pol into a "
                        "firmware image give --c-source OUT.c %s alone\n", in, in);
                return 2;
            }
            if (quantise_opt) {
                fprintf(stderr, "drl-export: --%s does not apply to a fixed-point policy (.pol) "
                        "input: it is not quantised (only --c-source is)\n", quantise_opt);
                return 2;
            }
            if (polx_read_file(in, &raw, &rawlen) != RL_OK) {
                fprintf(stderr, "drl-export: cannot read %s\n", in);
                return 1;
            }
            qeval_policy_t p;
            int qs = qeval_open(&p, FW_ADDR_OF(raw), (uint32_t)rawlen);
            int bad = qs != QEVAL_OK;
            if (bad)
                fprintf(stderr, "drl-export: %s: not a valid policy (%s)\n", in,
                        qs == QEVAL_ERR_CRC ? "CRC-32 mismatch" :
                        qs == QEVAL_ERR_LIMIT ? "a count over the evaluator's limits" : "format");
            else if (csrc && polx_write_c(csrc, raw, rawlen)) {
                fprintf(stderr, "drl-export: cannot write %s: %s\n", csrc, strerror(errno));
                bad = 1;
            }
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
    if (q.grid.kind == RBF_TILES) {
        /* The .pol format and the firmware carry the Gaussian grids, dense and compact. */
        fprintf(stderr, "drl-export: %s: a policy with --features %s; the firmware evaluates "
                        "gauss and compact policies only\n", in, rbf_kind_name(q.grid.kind));
        qtab_free(&q);
        return 2;
    }
    char why[320];
    /* The problems that exist: drl-train's, and drl-polgen's synthetic test shape "tiny". */
    if (!problem_find(q.problem) && strcmp(q.problem, "tiny")) {
        fprintf(stderr, "drl-export: %s: unknown problem '%s' (have:", in, q.problem);
        for (int i = 0; problem_list[i]; i++)
            fprintf(stderr, " %s", problem_list[i]->name);
        fprintf(stderr, " tiny)\n");
        qtab_free(&q);
        return 1;
    }
    if (qtab_check_weights(&q, why, sizeof why) != RL_OK) {
        fprintf(stderr, "drl-export: %s: %s\n", in, why);
        qtab_free(&q);
        return 1;
    }
    /* The states are read before anything is written: a bad line is an error up front. */
    float *states = NULL;
    long nstates = 0;
    if (states_path &&
        (nstates = polx_read_states(states_path, q.grid.ndims, &states, why, sizeof why)) < 0) {
        fprintf(stderr, "drl-export: --states %s: %s\n", states_path, why);
        qtab_free(&q);
        return 2;
    }
    long grid_states = 1;
    for (int d = 0; d < q.grid.ndims && grid_states <= POLX_MAX_GRID_STATES; d++)
        grid_states *= per_dim;
    if (grid_states > POLX_MAX_GRID_STATES) {
        fprintf(stderr, "drl-export: --grid %d: %d^%d states, over the %ld a comparison takes\n",
                per_dim, per_dim, q.grid.ndims, POLX_MAX_GRID_STATES);
        free(states);
        qtab_free(&q);
        return 2;
    }
    polx_opts_t o;
    polx_default_opts(&o, &q);
    o.gmin = (uint16_t)(gmin * 65536.0);
    if (drive) {
        double wmax = o.drive_w_max;
        int used = 0, nf = 0;
        if (!strcmp(drive, "none")) {
            o.drive = 0;
        } else if ((!strncmp(drive, "vw", 2) || !strncmp(drive, "va", 2)) &&
                   (drive[2] == '\0' ||
                    (drive[2] == ':' &&
                     ((nf = sscanf(drive + 3, "%d:%d%n:%lf%n", &o.drive_v, &o.drive_w, &used, &wmax,
                                   &used)) >= 2) && drive[3 + used] == '\0'))) {
            o.drive = drive[1] == 'w' ? 1 : 2;
            if (o.drive_v < 0 || o.drive_w < 0 || o.drive_v >= q.ncmd || o.drive_w >= q.ncmd ||
                !(wmax > 0 && wmax < 1000)) {
                fprintf(stderr, "drl-export: --drive %s: components must be in [0, %d) and WMAX "
                                "in (0, 1000) rad/s\n", drive, q.ncmd);
                free(states);
                qtab_free(&q);
                return 2;
            }
            o.drive_w_max = wmax;
        } else {
            fprintf(stderr, "drl-export: --drive \"%s\" is not none, vw, va, vw:V:W[:WMAX] or "
                            "va:V:W[:WMAX]\n", drive);
            free(states);
            qtab_free(&q);
            return 2;
        }
        (void)nf;
    }
    uint8_t *pol;
    size_t len;
    st = polx_build(&q, &o, &pol, &len);
    if (st) {
        fprintf(stderr, "drl-export: %s: cannot quantise: %s\n", in, rl_status_str(st));
        free(states);
        qtab_free(&q);
        return 1;
    }
    char kind[64] = "";
    if (q.grid.kind == RBF_COMPACT)
        snprintf(kind, sizeof kind, " (compact, support %g spacings, format version %u)",
                 q.grid.support, POL_VERSION_COMPACT);
    printf("policy %s/%s: %d dims, %d features%s, %d agents, %zu bytes, gmin %u/65536\n",
           q.problem, q.scheme, q.grid.ndims, q.grid.nfeatures, kind, q.nagents, len, o.gmin);
    if (len > STORE_ATMEGA64_POLICY_BYTES)
        printf("robot slot: does not fit: %zu bytes of policy, a robot slot takes %u (%zu too "
               "many); drl-flash will refuse it, drl-link --mode host can run it\n", len,
               STORE_ATMEGA64_POLICY_BYTES, len - STORE_ATMEGA64_POLICY_BYTES);
    else
        printf("robot slot: fits, %zu of %u bytes\n", len, STORE_ATMEGA64_POLICY_BYTES);
    int rc = 0;
    float *s;
    long n = polx_grid_states(&q, per_dim, &s);
    if (n == 0) {
        fprintf(stderr, "drl-export: --grid %d: %d^%d states, over the %ld a comparison takes\n",
                per_dim, per_dim, q.grid.ndims, POLX_MAX_GRID_STATES);
        free(pol);
        free(states);
        qtab_free(&q);
        return 2;
    }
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
    if (states) {
        polx_compare(&q, pol, len, states, nstates, &r);
        report("states", &q, &r);
    }
    if (outp && polx_write_file(outp, pol, len)) {
        fprintf(stderr, "drl-export: cannot write %s: %s\n", outp, strerror(errno));
        rc = 1;
    }
    if (csrc && polx_write_c(csrc, pol, len)) {
        fprintf(stderr, "drl-export: cannot write %s: %s\n", csrc, strerror(errno));
        rc = 1;
    }
    free(pol);
    free(states);
    qtab_free(&q);
    return rc;
}
