/* drl-avrsim and drl-avrprof: is a file an AVR ELF program? (simavr's loader crashes on some
 * files that are not, and takes others without complaint.) */
#ifndef AVRSIM_ELFCHECK_H
#define AVRSIM_ELFCHECK_H

/* 0 if path is an ELF file for the AVR (e_machine 83); else -1 after printing
 * "PROG: PATH: why" on stderr. */
int avr_elf_check(const char *prog, const char *path);

#endif
