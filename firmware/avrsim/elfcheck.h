/* drl-avrsim and drl-avrprof: is a file an AVR ELF program? (simavr's loader crashes on some
 * files that are not, and takes others without complaint.) And loading one. */
#ifndef AVRSIM_ELFCHECK_H
#define AVRSIM_ELFCHECK_H

#include "sim_elf.h"

/* 0 if path is an ELF file for the AVR (e_machine 83); else -1 after printing
 * "PROG: PATH: why" on stderr. */
int avr_elf_check(const char *prog, const char *path);

/* avr_elf_check, then simavr's loader into fw (zeroed first): 0, or -1 after printing
 * "PROG: PATH: why" on stderr. */
int avr_elf_load(const char *prog, const char *path, elf_firmware_t *fw);

#endif
