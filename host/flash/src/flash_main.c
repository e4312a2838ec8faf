/* drl-flash: uploads a fixed-point policy (.pol) to the robot over its serial protocol and
 * checks that the robot now runs it (see usage()). The file is checked on the host first, with
 * the firmware's own evaluator (robot/policy_check.h), and refused before the port is opened if
 * it is damaged or its scheme name contradicts its agents; a policy for another problem or
 * scheme than the robot's is refused unless --replace-problem. Every refusal names its cause. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fw/qeval.h"
#include "cli/cli.h"
#include "cli/io.h"
#include "export/polx.h"
#include "robot/client.h"
#include "robot/policy_check.h"

static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* --bench N: N random states inside the policy's grid box (first to last centre per
 * dimension), or with --bench-states FILE N states spread evenly over the file's (one per
 * line, ndims numbers: drl-states), as STATE frames; reports the robot's cycles per
 * decision and whether each answer equals the host build of the evaluator. */
static int bench(robot_client_t *l, const uint8_t *pol, size_t len, long n, const char *states_path)
{
    qeval_policy_t p;
    if (qeval_open(&p, FW_ADDR_OF(pol), (uint32_t)len) != QEVAL_OK) {
        fprintf(stderr, "drl-flash: --bench: not a valid policy\n");
        return 1;
    }
    float *states = NULL;
    long nstates = 0;
    char why[200];
    if (states_path &&
        (nstates = polx_read_states(states_path, p.ndims, &states, why, sizeof why)) < 0) {
        fprintf(stderr, "drl-flash: --bench-states %s: %s\n", states_path, why);
        free(states);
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
        if (robot_client_state(l, x, (uint8_t)p.ndims, &a) != ROBOT_OK || a.status != 0)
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
    robot_signature_t sig;
    char line[200];
    robot_signature_from_info(i, &sig);
    robot_signature_format(&sig, line, sizeof line);
    printf("problem signature: %s\n", line);
    char why[160];
    if (robot_scheme_mismatch(i->scheme, i->nagents, why, sizeof why))
        printf("warning: the live policy is not what its name says: %s\n", why);
}

static void usage(FILE *f)
{
    fprintf(f,
"usage: drl-flash --port DEV [options] [POLICY.pol]\n"
"Uploads POLICY.pol to the robot (drl-robot-emu, drl-avrsim or the MiaBot's serial port) and\n"
"checks that the robot now runs it; then prints the robot's INFO.\n"
"  --port DEV            serial device or pseudo-terminal (required)\n"
"  --info                only print the robot's firmware and live policy\n"
"  --mode direct|greedy  set the robot's mode (after an upload, if one is given)\n"
"  --timeout MS          reply timeout per attempt, 0..60000 (default 2000)\n"
"  --replace-problem     upload even if the policy's problem signature (problem and scheme,\n"
"                        dimensions, feature grid, agents, actions, drive mapping) differs\n"
"                        from the robot's\n"
"  --check               only check the file on the host (no port needed)\n"
"  --bench N             after the upload, N STATE frames (1..1000000): cycles per decision\n"
"  --bench-states FILE   with --bench: states from FILE (drl-states), else random\n"
"  --quiet               no progress\n"
"  --stop-after BYTES    test hook: cut the upload after BYTES (no commit)\n"
"  --corrupt-at BYTE     test hook: flip one bit of byte BYTE on the way\n"
"  -h, --help            this text\n"
"The file is checked first (format, version, sizes, CRC-32, limits) and refused before the\n"
"port is opened if it fails. Exit status: 0 ok, 1 refused or failed, 2 usage error.\n");
}

/* Reads a whole file; -1 on error (message printed). */
static int load_policy(const char *path, uint8_t **buf, size_t *len)
{
    if (io_read_file(path, 0, buf, len) != 0) {
        fprintf(stderr, "drl-flash: cannot read %s: %s\n", path, strerror(errno));
        return -1;
    }
    return 0;
}

static void print_refusal(const char *policy, const char *step, int st, int robot)
{
    if (st == ROBOT_ERR_ROBOT)
        fprintf(stderr, "drl-flash: upload of %s refused by the robot at %s: status %d: %s\n",
                policy, step, robot, robot_status_str(robot));
    else
        fprintf(stderr, "drl-flash: upload of %s failed at %s: status %d: %s\n", policy, step, st,
                robot_status_str(st));
}

int main(int argc, char **argv)
{
    const char *port = NULL, *policy = NULL;
    int info_only = 0, timeout = 2000, mode = -1, replace = 0, check_only = 0;
    long nbench = 0;
    const char *bench_states = NULL;
    robot_upload_opts_t o = {.stop_after = -1, .corrupt_at = -1, .verbose = 1};
    static const struct option opts[] = {
        {"port", required_argument, 0, 'p'},     {"info", no_argument, 0, 'i'},
        {"mode", required_argument, 0, 'm'},     {"timeout", required_argument, 0, 't'},
        {"stop-after", required_argument, 0, 'S'}, {"corrupt-at", required_argument, 0, 'C'},
        {"bench", required_argument, 0, 'b'},    {"bench-states", required_argument, 0, 'B'},
        {"quiet", no_argument, 0, 'q'},          {"replace-problem", no_argument, 0, 'R'},
        {"check", no_argument, 0, 'c'},          {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    static const char *const modes[] = {"direct", "greedy", NULL};
    const char *me = "drl-flash";
    io_init(me);
    int c;
    while ((c = cli_getopt_fn(me, usage, argc, argv, opts, NULL)) != -1) {
        int bad = 0;
        switch (c) {
        case 'p': port = optarg; break;
        case 'i': info_only = 1; break;
        case 'm': bad = (mode = cli_choice(me, "--mode", optarg, modes)) < 0; break;
        case 't': bad = cli_int(me, "--timeout", optarg, 0, 60000, &timeout); break;
        case 'S': bad = cli_long(me, "--stop-after", optarg, 0, 1L << 30, &o.stop_after); break;
        case 'C': bad = cli_long(me, "--corrupt-at", optarg, 0, 1L << 30, &o.corrupt_at); break;
        case 'b': bad = cli_long(me, "--bench", optarg, 1, 1000000, &nbench); break;
        case 'B': bench_states = optarg; break;
        case 'q': o.verbose = 0; break;
        case 'R': replace = 1; break;
        case 'c': check_only = 1; break;
        }
        if (bad)
            return 2;
    }
    if (optind < argc)
        policy = argv[optind++];
    if (optind < argc) {
        fprintf(stderr, "drl-flash: one policy at a time (extra argument \"%s\")\n", argv[optind]);
        return 2;
    }
    if (check_only && !policy) {
        fprintf(stderr, "drl-flash: --check needs a POLICY.pol\n");
        return 2;
    }
    if (!check_only && (!port || (!policy && !info_only && mode < 0))) {
        fprintf(stderr, "drl-flash: need --port DEV and a policy (or --info / --mode); see --help\n");
        return 2;
    }
    if (bench_states && !nbench) {
        fprintf(stderr, "drl-flash: --bench-states does not apply without --bench N (see "
                        "--help)\n");
        return 2;
    }
    if ((nbench || bench_states) && !policy) {
        fprintf(stderr, "drl-flash: --bench needs a POLICY.pol to upload\n");
        return 2;
    }
    uint8_t *pol = NULL;
    size_t len = 0;
    robot_signature_t fsig;
    if (policy) {
        if (load_policy(policy, &pol, &len))
            return 1;
        char why[256];
        int st = robot_policy_check(pol, len, NULL, &fsig, why, sizeof why);
        if (st != QEVAL_OK) {
            fprintf(stderr, "drl-flash: %s refused before upload: %s\n", policy, why);
            free(pol);
            return 1;
        }
        if (len > ROBOT_SLOT_POLICY_BYTES) {
            fprintf(stderr, "drl-flash: %s refused before upload: size: %zu bytes, a robot slot "
                            "takes %u bytes of policy\n", policy, len, ROBOT_SLOT_POLICY_BYTES);
            free(pol);
            return 1;
        }
        if (check_only) {
            char line[200];
            robot_signature_format(&fsig, line, sizeof line);
            printf("%s: valid, %zu bytes, %s\n", policy, len, line);
            free(pol);
            return 0;
        }
    }
    robot_client_t l;
    robot_status_t ost = robot_client_open(&l, port);
    if (ost != ROBOT_OK) {
        fprintf(stderr, "drl-flash: %s: %s\n", port,
                ost == ROBOT_ERR_NOT_TTY ? "not a serial device or pseudo-terminal"
                                         : "cannot open (is the robot or emulator running?)");
        free(pol);
        return 1;
    }
    l.timeout_ms = timeout;
    int rc = 0;
    proto_info_t info;
    if (policy) {
        int st = robot_client_info(&l, &info);
        if (st != ROBOT_OK) {
            fprintf(stderr, "drl-flash: no answer to INFO before the upload (status %d: %s)\n",
                    st, robot_status_str(st));
            rc = 1;
        } else if (len > info.slot_capacity) {
            fprintf(stderr, "drl-flash: %s refused before upload: size: %zu bytes, the robot's "
                            "slot takes %u\n", policy, len, (unsigned)info.slot_capacity);
            rc = 1;
        } else if (info.live_slot != 0xFF) {
            robot_signature_t rsig;
            robot_signature_from_info(&info, &rsig);
            if (!robot_signature_equal(&fsig, &rsig)) {
                char a[200], b[200];
                robot_signature_format(&fsig, a, sizeof a);
                robot_signature_format(&rsig, b, sizeof b);
                fprintf(stderr, "drl-flash: %s is for another problem or scheme than the robot's%s\n"
                                "  file:  %s\n  robot: %s\n", policy,
                        replace ? "; replacing it (--replace-problem)" :
                                  "; refused (give --replace-problem to replace it)", a, b);
                if (!replace)
                    rc = 1;
            }
        }
        if (rc) {
            free(pol);
            robot_client_close(&l);
            return rc;
        }
        int robot = 0;
        const char *step = "";
        int ust = robot_client_upload(&l, pol, len, &o, &robot, &step);
        if (ust == ROBOT_OK && nbench > 0 && o.stop_after < 0 &&
            bench(&l, pol, len, nbench, bench_states))
            rc = 1;
        if (o.stop_after >= 0 && ust == ROBOT_OK) {
            printf("upload stopped after %ld bytes (test hook)\n", o.stop_after);
        } else if (ust) {
            print_refusal(policy, step, ust, robot);
            rc = 1;
        } else {
            printf("uploaded and verified %s\n", policy);
        }
        free(pol);
    }
    if (mode >= 0) {
        int st = robot_client_mode(&l, mode ? PROTO_MODE_GREEDY : PROTO_MODE_DIRECT);
        if (st) {
            fprintf(stderr, "drl-flash: mode: status %d: %s\n", st, robot_status_str(st));
            rc = 1;
        }
    }
    int st = robot_client_info(&l, &info);
    if (st) {
        fprintf(stderr, "drl-flash: no answer to INFO (status %d: %s)\n", st, robot_status_str(st));
        rc = 1;
    } else {
        print_info(&info);
    }
    robot_client_close(&l);
    return rc;
}
