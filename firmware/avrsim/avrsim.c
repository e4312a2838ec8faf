/* drl-avrsim: runs the real AVR firmware image (the ATmega128 simavr build) in libsimavr.
 *
 *   drl-avrsim [--link PATH] [--fast] [--quiet] [--stats FILE] [--max-seconds S]
 *              [--flash-image FILE] FIRMWARE.elf
 *
 * USART0 is bridged to a new pseudo-terminal whose name is printed first ("pty /dev/pts/N"), so
 * drl-flash, drl-link or a terminal can talk to the firmware as to the robot. USART1 (the wheel
 * processor link) is decoded and each change of the wheel command printed ("wheels L R t=MS",
 * simulated ms; the firmware repeats the command on every stop, and a flood of stops printed
 * line by line blocked the simulation once its reader fell behind: it went deaf).
 * The pty is read as fast as it fills, into a queue of 1024 bytes (89 ms at 115200 baud, a
 * USB serial adapter's buffer); the UART model takes bytes at its baud rate, and what arrives
 * beyond the queue is dropped and counted ("line overrun N bytes" on stderr at exit), as a
 * real line loses what is sent faster than it carries. Before, the pty's own buffer (about
 * 19 KB) queued in front as well, and a flood left seconds of old bytes for every new frame to
 * wait behind.
 * Replies to STATE frames are decoded on their way out and their cycle count (Timer1, measured
 * by the firmware around the decision) printed and summarised at exit ("decisions N cycles
 * mean M min A max B"); --stats writes the summary to FILE too.
 * The simulation is paced to wall-clock time (the firmware's timeouts are in simulated ms)
 * unless --fast is given. SIGINT/SIGTERM end it.
 * --flash-image FILE keeps the chip's non-volatile memory across runs, as a real chip keeps it
 * across power cuts: FILE holds the whole flash, then the whole EEPROM. At start the program
 * (the ELF's .text/.data and .bootloader) is written over the flash FILE held, so the policy
 * slots keep what the firmware wrote there; every flash page the firmware writes with SPM is
 * written to FILE at once (one pwrite per page, in the order the firmware wrote them), and the
 * EEPROM whenever it changed. Killing drl-avrsim at any point is then a power cut. */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <gelf.h>
#include <libelf.h>

#include "cli/io.h"
#include "avr_eeprom.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "sim_irq.h"

#include "elf_release.h"

#include "fw/proto.h"
#include "fw/proto_msg.h"
#include "elfcheck.h"
#include "pty.h"
#include "cli/cli.h"

static volatile sig_atomic_t stop;
static void on_signal(int sig) { (void)sig; stop = 1; }

static avr_t *avr;
static int pty_fd = -1;
static avr_irq_t *uart0_in;
static int xon = 1;
static uint8_t inq[1024];
static size_t inq_head, inq_tail;
static int quiet;
static char wline[64];
static size_t wlen;
static int wheels_known, wheel_l, wheel_r; /* the last wheel command printed */
static unsigned long long overrun;       /* bytes from the pty dropped: the queue was full */
static proto_parser_t out_parser;
static uint64_t ndec, sum_cyc, min_cyc = UINT64_MAX, max_cyc;

/* --flash-image: the non-volatile memory file (flash, then EEPROM). */
static int nv_fd = -1;
static uint8_t *nv_flash;  /* the flash as last written to the file */
static uint8_t *nv_ee;     /* the EEPROM as last written */
static uint32_t nv_flash_bytes, nv_ee_bytes;

static int nv_read_ee(uint8_t *out)
{
    avr_eeprom_desc_t d = {.ee = NULL, .offset = 0, .size = nv_ee_bytes};
    if (!nv_ee_bytes || avr_ioctl(avr, AVR_IOCTL_EEPROM_GET, &d) != 0 || !d.ee)
        return -1;
    memcpy(out, d.ee, nv_ee_bytes);
    return 0;
}

/* Opens FILE (created from the ELF's flash and an erased EEPROM if missing or of another size),
 * loads the flash outside the program's sections and the EEPROM from it. keep[] marks the
 * program's bytes. */
static int nv_open(const char *path, const uint8_t *keep)
{
    nv_flash_bytes = avr->flashend + 1u;
    nv_ee_bytes = avr->e2end ? avr->e2end + 1u : 0;
    size_t total = (size_t)nv_flash_bytes + nv_ee_bytes;
    nv_flash = malloc(nv_flash_bytes);
    nv_ee = malloc(nv_ee_bytes ? nv_ee_bytes : 1);
    if (!nv_flash || !nv_ee)
        return -1;
    nv_fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (nv_fd < 0)
        return -1;
    struct stat st;
    uint8_t *img = malloc(total);
    if (!img || fstat(nv_fd, &st) != 0)
        return -1;
    int have = (size_t)st.st_size == total && pread(nv_fd, img, total, 0) == (ssize_t)total;
    if (!have && st.st_size != 0) {
        fprintf(stderr, "drl-avrsim: --flash-image %s: %lld bytes, not the %zu of a %s image "
                        "(flash %u + EEPROM %u)\n", path, (long long)st.st_size, total, avr->mmcu,
                (unsigned)nv_flash_bytes, (unsigned)nv_ee_bytes);
        free(img);
        return -2;
    }
    if (have) {
        for (uint32_t a = 0; a < nv_flash_bytes; a++)
            if (!keep[a])
                avr->flash[a] = img[a];
        avr_eeprom_desc_t d = {.ee = img + nv_flash_bytes, .offset = 0, .size = nv_ee_bytes};
        if (nv_ee_bytes)
            avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &d);
    }
    memcpy(nv_flash, avr->flash, nv_flash_bytes);
    if (nv_read_ee(nv_ee) != 0)
        memset(nv_ee, 0xFF, nv_ee_bytes);
    memcpy(img, nv_flash, nv_flash_bytes);
    memcpy(img + nv_flash_bytes, nv_ee, nv_ee_bytes);
    /* the program as loaded now is what the chip holds: write the whole image once */
    int ok = pwrite(nv_fd, img, total, 0) == (ssize_t)total;
    free(img);
    if (!quiet)
        printf("flash image %s: %s\n", path, have ? "restored" : "new");
    return ok ? 0 : -1;
}

/* After an SPM instruction: the page it addressed (RAMPZ:Z), if it changed, goes to the file. */
static void nv_sync_flash(void)
{
    const uint32_t page = 256;
    uint32_t z = (uint32_t)avr->data[30] | (uint32_t)avr->data[31] << 8;
    if (avr->rampz)
        z |= (uint32_t)avr->data[avr->rampz] << 16;
    uint32_t a = z & ~(page - 1u);
    if (a + page > nv_flash_bytes || !memcmp(avr->flash + a, nv_flash + a, page))
        return;
    memcpy(nv_flash + a, avr->flash + a, page);
    if (pwrite(nv_fd, nv_flash + a, page, a) != (ssize_t)page)
        fprintf(stderr, "drl-avrsim: flash image write failed: %s\n", strerror(errno));
}

static void nv_sync_ee(void)
{
    static uint8_t now[65536];
    if (nv_ee_bytes > sizeof now || nv_read_ee(now) != 0 || !memcmp(now, nv_ee, nv_ee_bytes))
        return;
    memcpy(nv_ee, now, nv_ee_bytes);
    if (pwrite(nv_fd, nv_ee, nv_ee_bytes, nv_flash_bytes) != (ssize_t)nv_ee_bytes)
        fprintf(stderr, "drl-avrsim: EEPROM image write failed: %s\n", strerror(errno));
}

/* 1 if the instruction at the program counter is SPM (0x95E8) or SPM Z+ (0x95F8). */
static int at_spm(void)
{
    uint32_t pc = avr->pc;
    if (pc + 1 > avr->flashend)
        return 0;
    uint16_t op = (uint16_t)(avr->flash[pc] | avr->flash[pc + 1] << 8);
    return op == 0x95E8 || op == 0x95F8;
}

/* simavr's ELF loader takes .text and .data only; the firmware's SPM code lives in its own
 * .bootloader section at the top of flash, so copy that (and any other loadable code section
 * outside .text) into flash here. */
static int load_extra_sections(const char *path, uint8_t *keep)
{
    if (elf_version(EV_CURRENT) == EV_NONE)
        return -1;
    int fd = open(path, O_RDONLY);
    if (fd < 0)
        return -1;
    Elf *e = elf_begin(fd, ELF_C_READ, NULL);
    size_t shstrndx;
    if (!e || elf_getshdrstrndx(e, &shstrndx) != 0) {
        close(fd);
        return -1;
    }
    Elf_Scn *scn = NULL;
    while ((scn = elf_nextscn(e, scn))) {
        GElf_Shdr sh;
        gelf_getshdr(scn, &sh);
        const char *name = elf_strptr(e, shstrndx, sh.sh_name);
        if (!name || sh.sh_type != SHT_PROGBITS || !(sh.sh_flags & SHF_ALLOC))
            continue;
        if (strcmp(name, ".bootloader") && strcmp(name, ".polslot0"))
            continue;
        Elf_Data *d = elf_getdata(scn, NULL);
        if (d && sh.sh_addr + d->d_size <= (uint64_t)avr->flashend + 1) {
            memcpy(avr->flash + sh.sh_addr, d->d_buf, d->d_size);
            /* the boot code is program; a baked policy (.polslot0) is only the first contents
             * of its slot, which a flash image overrides */
            if (keep && !strcmp(name, ".bootloader"))
                memset(keep + sh.sh_addr, 1, d->d_size);
            if (!quiet)
                printf("loaded %s: %zu bytes at 0x%05llx\n", name, d->d_size,
                       (unsigned long long)sh.sh_addr);
        }
    }
    elf_end(e);
    close(fd);
    return 0;
}

static uint32_t sim_ms(void)
{
    return (uint32_t)(avr->cycle * 1000ull / avr->frequency);
}

static void uart0_out(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    uint8_t b = (uint8_t)value;
    if (pty_fd >= 0) {
        for (int tries = 0; tries < 100; tries++) {
            ssize_t k = write(pty_fd, &b, 1);
            if (k == 1 || (k < 0 && errno != EAGAIN))
                break;
            struct pollfd p = {.fd = pty_fd, .events = POLLOUT};
            poll(&p, 1, 10);
        }
    }
    if (proto_parser_feed(&out_parser, b, sim_ms()) == PROTO_EV_FRAME &&
        out_parser.type == (PROTO_T_STATE | PROTO_T_REPLY)) {
        proto_action_t a;
        if (proto_action_unpack(out_parser.payload, out_parser.len, &a) == PROTO_OK && a.status == 0) {
            ndec++;
            sum_cyc += a.cycles;
            if (a.cycles < min_cyc)
                min_cyc = a.cycles;
            if (a.cycles > max_cyc)
                max_cyc = a.cycles;
            if (!quiet) {
                printf("decision cycles %u features %u actions", (unsigned)a.cycles,
                       (unsigned)a.nfeat_used);
                for (int i = 0; i < a.nagents && i < 4; i++)
                    printf(" %u", a.action[i]);
                printf(" t=%u\n", (unsigned)sim_ms());
                fflush(stdout);
            }
        }
    }
}

static void uart1_out(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    char c = (char)value;
    if (c == '\n') {
        wline[wlen] = '\0';
        int l, r;
        if (sscanf(wline, "[=%d,%d]", &l, &r) == 2) {
            if (!wheels_known || l != wheel_l || r != wheel_r) {
                printf("wheels %d %d t=%u\n", l, r, (unsigned)sim_ms());
                fflush(stdout);
            }
            wheels_known = 1;
            wheel_l = l;
            wheel_r = r;
        } else {
            printf("wheel-link %s\n", wline);
            fflush(stdout);
        }
        wlen = 0;
    } else if (wlen < sizeof wline - 1) {
        wline[wlen++] = c;
    }
}

static void uart0_xon(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq; (void)value; (void)param;
    xon = 1;
}

static void uart0_xoff(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq; (void)value; (void)param;
    xon = 0;
}

static void no_stdio(char uart)
{
    uint32_t f = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS(uart), &f);
    f &= ~(uint32_t)(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS(uart), &f);
}

static void summary(FILE *f)
{
    fprintf(f, "decisions %llu cycles mean %.0f min %llu max %llu\n", (unsigned long long)ndec,
            ndec ? (double)sum_cyc / (double)ndec : 0.0, (unsigned long long)(ndec ? min_cyc : 0),
            (unsigned long long)max_cyc);
}

static void usage(FILE *f)
{
    fprintf(f,
"usage: drl-avrsim [options] FIRMWARE.elf\n"
"Runs the AVR firmware image (build/firmware/atmega128-sim/drl-fw.elf) in libsimavr with\n"
"USART0 on a new pseudo-terminal (its name printed first: \"pty /dev/pts/N\").\n"
"  --link PATH          also make PATH a symbolic link to the pty\n"
"  --flash-image FILE   keep flash and EEPROM in FILE across runs (created if missing)\n"
"  --fast               do not pace the simulation to wall-clock time\n"
"  --max-seconds S      stop after S simulated seconds (0 < S <= 1e6; default: run until\n"
"                       SIGINT/SIGTERM)\n"
"  --stats FILE         write the decision-cycle summary to FILE at exit\n"
"  --quiet              no per-decision lines\n"
"  -h, --help           this text\n"
"Exit status: 0 stopped by a signal or --max-seconds, 1 the firmware crashed or could not be\n"
"loaded, 2 usage error.\n");
}

int main(int argc, char **argv)
{
    io_init("drl-avrsim");
    const char *elf = NULL, *link = NULL, *stats = NULL, *image = NULL;
    int fast = 0;
    double max_seconds = 0;
    static const struct option opts[] = {
        {"help", no_argument, 0, 'h'},         {"link", required_argument, 0, 'l'},
        {"stats", required_argument, 0, 's'},  {"max-seconds", required_argument, 0, 'm'},
        {"fast", no_argument, 0, 'f'},         {"quiet", no_argument, 0, 'q'},
        {"flash-image", required_argument, 0, 'i'}, {0, 0, 0, 0}};
    int c;
    while ((c = cli_getopt_fn("drl-avrsim", usage, argc, argv, opts, NULL)) != -1) {
        int bad = 0;
        switch (c) {
        case 'l': link = optarg; break;
        case 's': stats = optarg; break;
        case 'm': bad = cli_double("drl-avrsim", "--max-seconds", optarg, 1e-6, 1e6, &max_seconds); break;
        case 'f': fast = 1; break;
        case 'q': quiet = 1; break;
        case 'i': image = optarg; break;
        }
        if (bad)
            return 2;
    }
    /* simavr's log level, checked like an option (0 none .. 4 trace; default 1, errors) */
    int log_level = 1;
    if (getenv("DRL_AVRSIM_LOG") &&
        cli_int("drl-avrsim", "DRL_AVRSIM_LOG", getenv("DRL_AVRSIM_LOG"), 0, 4, &log_level))
        return 2;
    if (optind + 1 != argc) {
        fprintf(stderr, "drl-avrsim: give exactly one FIRMWARE.elf\n");
        usage(stderr);
        return 2;
    }
    elf = argv[optind];
    elf_firmware_t fw;
    if (avr_elf_load("drl-avrsim", elf, &fw) != 0)
        return 1;
    if (!fw.mmcu[0])
        snprintf(fw.mmcu, sizeof fw.mmcu, "atmega128");
    if (!fw.frequency)
        fw.frequency = 14745600;
    avr = avr_make_mcu_by_name(fw.mmcu);
    if (!avr) {
        fprintf(stderr, "drl-avrsim: simavr has no core %s\n", fw.mmcu);
        return 1;
    }
    if (fw.flashsize == 0) {
        fprintf(stderr, "drl-avrsim: %s has no code for the AVR's flash\n", elf);
        return 1;
    }
    avr_init(avr);
    avr_load_firmware(avr, &fw);
    uint8_t *keep = calloc(avr->flashend + 1u, 1);
    if (!keep)
        return 1;
    memset(keep, 1, fw.flashsize < avr->flashend + 1u ? fw.flashsize : avr->flashend + 1u);
    if (load_extra_sections(elf, keep) != 0)
        fprintf(stderr, "drl-avrsim: cannot read the sections of %s\n", elf);
    if (image) {
        int st = nv_open(image, keep);
        if (st != 0) {
            if (st == -1)
                fprintf(stderr, "drl-avrsim: --flash-image %s: %s\n", image, strerror(errno));
            return st == -2 ? 2 : 1;
        }
    }
    free(keep);
    avr->frequency = fw.frequency;
    avr->log = (uint8_t)log_level;

    no_stdio('0');
    no_stdio('1');
    proto_parser_init(&out_parser);
    uart0_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            uart0_out, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                            uart0_xon, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                            uart0_xoff, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('1'), UART_IRQ_OUTPUT),
                            uart1_out, NULL);

    char name[128];
    int pty_slave; /* held open for the life of the program, as the host board does */
    pty_fd = pty_open_raw(name, sizeof name, &pty_slave);
    if (pty_fd < 0) {
        perror("drl-avrsim: pty");
        return 1;
    }
    if (pty_link("drl-avrsim", name, link) != 0)
        return 1;
    /* --stats is opened (beside its final name) before the run, so a folder or a read-only
     * place is refused now, not after the simulation. */
    io_atomic_t stats_out;
    if (stats && io_atomic_open(&stats_out, stats) != 0) {
        fprintf(stderr, "drl-avrsim: --stats %s: %s\n", stats, strerror(errno));
        pty_unlink(name, link);
        return 1;
    }

    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGPIPE, SIG_IGN);
    printf("pty %s\nmcu %s %u Hz\n", name, fw.mmcu, (unsigned)avr->frequency);
    fflush(stdout);

    const double t0 = io_now();
    int state = cpu_Running, crashed = 0;
    /* DRL_AVRSIM_TRACE=1: keep the last 64 program counters and print them if the firmware
     * crashes (a debugging aid; slows the simulation a little). */
    int trace = getenv("DRL_AVRSIM_TRACE") != NULL;
    uint32_t pcs[4096];
    unsigned npc = 0;
    while (!stop) {
        /* A slice of at most 2000 instructions or 0.25 ms of simulated time (the firmware
         * sleeps between interrupts, and a sleep jumps to the next timer event): then the pty. */
        const avr_cycle_count_t slice_end = avr->cycle + avr->frequency / 4000;
        for (int i = 0; i < 2000 && avr->cycle < slice_end && state != cpu_Done &&
                        state != cpu_Crashed;
             i++) {
            if (trace)
                pcs[npc++ % 4096] = avr->pc;
            int spm = nv_fd >= 0 && at_spm();
            state = avr_run(avr);
            if (spm)
                nv_sync_flash();
        }
        if (nv_fd >= 0)
            nv_sync_ee();
        if (state == cpu_Done || state == cpu_Crashed) {
            for (unsigned k = npc > 4096 ? npc - 4096 : 0; trace && k < npc; k++)
                fprintf(stderr, "pc 0x%05x\n", (unsigned)pcs[k % 4096]);
            fprintf(stderr, "drl-avrsim: firmware %s at cycle %llu, pc 0x%05x\n",
                    state == cpu_Done ? "stopped" : "crashed", (unsigned long long)avr->cycle,
                    (unsigned)avr->pc);
            crashed = 1;
            break;
        }
        double sim = (double)avr->cycle / avr->frequency;
        if (max_seconds > 0 && sim >= max_seconds)
            break;
        /* the pty: take what is there, hand bytes to the UART while it accepts them */
        for (;;) {
            uint8_t buf[1024];
            ssize_t k = read(pty_fd, buf, sizeof buf);
            if (k <= 0)
                break;
            for (ssize_t j = 0; j < k; j++) {
                if (inq_head - inq_tail < sizeof inq)
                    inq[(inq_head++) % sizeof inq] = buf[j];
                else
                    overrun++;
            }
        }
        while (xon && inq_tail != inq_head)
            avr_raise_irq(uart0_in, inq[(inq_tail++) % sizeof inq]);
        if (!fast) {
            double ahead = sim - (io_now() - t0);
            if (ahead > 0.002) {
                struct pollfd p = {.fd = pty_fd, .events = POLLIN};
                poll(&p, 1, (int)(ahead * 1000));
            }
        }
    }
    summary(stdout);
    fflush(stdout);
    if (overrun)
        fprintf(stderr, "drl-avrsim: line overrun %llu bytes (sent faster than 115200 baud "
                "carries them)\n", overrun);
    int rc = crashed;
    if (stats) {
        summary(stats_out.f);
        if (io_atomic_commit(&stats_out) != 0) {
            fprintf(stderr, "drl-avrsim: writing --stats %s failed: %s\n", stats,
                    strerror(errno));
            rc = 1;
        }
    }
    pty_unlink(name, link);
    elf_firmware_release(&fw);
    return rc;
}
