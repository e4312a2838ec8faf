/* The memory elf_read_firmware (libsimavr) allocates in an elf_firmware_t: the section images
 * and the symbol table. simavr has no function to release it; avr_load_firmware copies what the
 * core needs, so the programs release it when they are done with the core. */
#ifndef AVRSIM_ELF_RELEASE_H
#define AVRSIM_ELF_RELEASE_H

#include <stdlib.h>

#include <sim_elf.h>

static inline void elf_firmware_release(elf_firmware_t *fw)
{
    free(fw->flash);
    free(fw->eeprom);
    free(fw->fuse);
    free(fw->lockbits);
#if ELF_SYMBOLS
    for (uint32_t i = 0; i < fw->symbolcount; i++)
        free(fw->symbol[i]);
    free(fw->symbol);
#endif
    fw->flash = fw->eeprom = fw->fuse = fw->lockbits = NULL;
}

#endif
