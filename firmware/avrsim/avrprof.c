/* drl-avrprof: a cycle profile of an AVR program in libsimavr.
 *
 *   drl-avrprof [--mcu NAME] [--max-cycles N] PROGRAM.elf OUT.tsv
 *
 * Runs PROGRAM (ATmega128 core by default, the simavr stand-in for the ATmega64) until it
 * sleeps with interrupts off (simavr's "done"), crashes, or has run N cycles (default 10^9),
 * and writes OUT.tsv: one line "pc<TAB>cycles" (byte address in hex, cycles spent in the
 * instruction at that address) for every instruction that ran. Prints the total cycles and how
 * the run ended; exits 0 only if the program stopped by itself. drl-avr-profile turns the
 * file into a table of functions and source lines (firmware/README.md, "Decision cost"). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/io.h"
#include "elfcheck.h"
#include "cli/cli.h"
#include "sim_avr.h"
#include "sim_elf.h"

#include "elf_release.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: drl-avrprof [--mcu NAME] [--max-cycles N] PROGRAM.elf OUT.tsv\n"
               "Cycle profile of an AVR program in libsimavr: OUT.tsv gets pc<TAB>cycles for\n"
               "every instruction that ran.\n"
               "  --mcu NAME        simavr core (default atmega128)\n"
               "  --max-cycles N    stop after N cycles (1..10^12, default 10^9)\n"
               "  -h, --help        this text\n");
}

int main(int argc, char **argv)
{
    io_init("drl-avrprof");
    const char *mcu = "atmega128", *elf = NULL, *out = NULL;
    unsigned long long max_cycles = 1000000000ull;
    static const struct option opts[] = {{"help", no_argument, 0, 'h'},
                                         {"mcu", required_argument, 0, 'm'},
                                         {"max-cycles", required_argument, 0, 'c'},
                                         {0, 0, 0, 0}};
    int c;
    double mc;
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (c) {
        case 'h': usage(stdout); return 0;
        case 'm': mcu = optarg; break;
        case 'c':
            if (cli_double("drl-avrprof", "--max-cycles", optarg, 1, 1e12, &mc))
                return 2;
            max_cycles = (unsigned long long)mc;
            break;
        default: usage(stderr); return 2;
        }
    }
    if (optind + 2 != argc) {
        usage(stderr);
        return 2;
    }
    elf = argv[optind];
    out = argv[optind + 1];
    if (io_same_file(elf, out)) {
        fprintf(stderr, "drl-avrprof: OUT.tsv %s is the program %s itself: give another name\n",
                out, elf);
        return 2;
    }
    if (io_is_dir(out)) {
        fprintf(stderr, "drl-avrprof: OUT.tsv %s is a folder: give a file name\n", out);
        return 2;
    }
    elf_firmware_t fw;
    if (avr_elf_load("drl-avrprof", elf, &fw) != 0)
        return 1;
    avr_t *avr = avr_make_mcu_by_name(mcu);
    if (!avr) {
        fprintf(stderr, "drl-avrprof: simavr has no core %s\n", mcu);
        return 1;
    }
    avr_init(avr);
    avr->frequency = 14745600;
    avr_load_firmware(avr, &fw);
    /* cycles per instruction address (word index); flash is at most 128 KB here */
    size_t nwords = ((size_t)avr->flashend + 1u) / 2u;
    unsigned long long *hist = calloc(nwords, sizeof *hist);
    if (!hist) {
        fprintf(stderr, "drl-avrprof: out of memory\n");
        return 1;
    }
    int state = cpu_Running;
    while (state != cpu_Done && state != cpu_Crashed && avr->cycle < max_cycles) {
        uint32_t pc = avr->pc;
        avr_cycle_count_t c0 = avr->cycle;
        state = avr_run(avr);
        hist[(pc / 2u) % nwords] += avr->cycle - c0;
    }
    io_atomic_t a;
    if (io_atomic_open(&a, out) != 0) {
        fprintf(stderr, "drl-avrprof: cannot write %s: %s\n", out, strerror(errno));
        return 1;
    }
    unsigned long long total = 0;
    for (size_t i = 0; i < nwords; i++)
        if (hist[i]) {
            char line[64];
            int n = snprintf(line, sizeof line, "%zx\t%llu\n", 2u * i, hist[i]);
            io_atomic_write(&a, line, (size_t)n);
            total += hist[i];
        }
    if (io_atomic_commit(&a) != 0) {
        fprintf(stderr, "drl-avrprof: cannot write %s: %s\n", out, strerror(errno));
        return 1;
    }
    const char *how = state == cpu_Done      ? "stopped"
                      : state == cpu_Crashed ? "crashed"
                                             : "cycle limit";
    printf("cycles %llu profiled %llu, %s at pc 0x%05x\n", (unsigned long long)avr->cycle, total,
           how, (unsigned)avr->pc);
    free(hist);
    elf_firmware_release(&fw);
    avr_terminate(avr); /* the core's own allocations (flash, data, io, irqs) */
    free(avr);
    return state == cpu_Done ? 0 : 1;
}
