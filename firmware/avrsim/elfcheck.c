#include "elfcheck.h"

#include <errno.h>
#include <fcntl.h>
#include <gelf.h>
#include <libelf.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int avr_elf_check(const char *prog, const char *path)
{
    int fd = open(path, O_RDONLY);
    if (fd < 0) {
        fprintf(stderr, "%s: cannot open %s: %s\n", prog, path, strerror(errno));
        return -1;
    }
    int ok = -1;
    const char *why = "not an ELF file";
    if (elf_version(EV_CURRENT) != EV_NONE) {
        Elf *e = elf_begin(fd, ELF_C_READ, NULL);
        GElf_Ehdr eh;
        if (e && elf_kind(e) == ELF_K_ELF && gelf_getehdr(e, &eh)) {
            if (eh.e_machine != 83 /* EM_AVR */)
                why = "an ELF file for another machine than the AVR";
            else
                ok = 0;
        }
        if (e)
            elf_end(e);
    }
    close(fd);
    if (ok)
        fprintf(stderr, "%s: %s: %s (give an AVR program, e.g. "
                        "build/firmware/atmega128-sim/drl-fw.elf)\n", prog, path, why);
    return ok;
}

int avr_elf_load(const char *prog, const char *path, elf_firmware_t *fw)
{
    if (avr_elf_check(prog, path) != 0)
        return -1;
    memset(fw, 0, sizeof *fw);
    if (elf_read_firmware(path, fw) != 0) {
        fprintf(stderr, "%s: %s: not a readable AVR ELF file\n", prog, path);
        return -1;
    }
    return 0;
}
