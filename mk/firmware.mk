# Robot firmware: AVR images, size report, flashing, fuzzing.
#
#   make firmware                       build/firmware/atmega64/ (ELF, HEX, size report) and the
#                                       simavr image build/firmware/atmega128-sim/; fails if flash
#                                       or static RAM exceed the chip
#   make flash PORT=/dev/rfcomm0 POLICY=p.pol   upload a policy over the serial protocol, verify
#   make flash-isp POLICY=p.pol [ISP=usbasp ISP_PORT=usb]   bake the policy into slot 0 and
#                                       write the whole image with avrdude (fuses unchanged:
#                                       BOOTRST unprogrammed, boot lock bits open for SPM)
#   make fuzz [FUZZ_TIME=300]           libFuzzer run of the frame parser (clang)
#   make firmware-bench                 cycles per decision in simavr (tools/bench.d/40-firmware.sh)
#   make firmware-profile POLICY=p.pol STATES=s.txt [PROFILE_N=200]
#                                       where those cycles go, by function and source line
#                                       (tools/avr_profile.py, drl-avrprof)

# Debian packages: gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev avrdude clang
# libclang-rt-14-dev, all already in the Makefile's APT_PKGS.

.PHONY: firmware firmware-avr flash flash-isp fuzz firmware-bench firmware-profile

FW_OUT     := $(BUILD)/firmware
FW_F_CPU   := 14745600UL
FW_SRCS    := firmware/common/crc.c firmware/proto/proto.c firmware/proto/proto_msg.c \
              firmware/qeval/qeval.c firmware/qeval/mac_avr.S firmware/qeval/gauss_table.c firmware/store/store.c \
              firmware/app/app.c firmware/board/atmega64/hal_avr.c firmware/board/atmega64/main.c
FW_DEPS    := $(FW_SRCS) $(wildcard firmware/include/fw/*.h) mk/firmware.mk
FW_CFLAGS  := -std=gnu11 -Os -DF_CPU=$(FW_F_CPU) -Wall -Wextra -Werror -Wshadow \
              -Wmissing-prototypes -Wno-unused-parameter -ffunction-sections -fdata-sections \
              -fno-tree-loop-distribute-patterns -Ifirmware/include
# -Os for the flash budget; firmware/qeval/qeval.c raises itself to -O2 (the decision path).
FW_LDFLAGS := -Wl,--gc-sections
# Flash budget: the application must end below slot 0 (0x4800); RAM: .data + .bss must leave
# FW_STACK bytes of the 4 KB for the stack (the deepest path, a STATE frame, uses about 200).
FW_APP_MAX := 18432
FW_RAM     := 4096
FW_STACK   := 512

#> firmware            the AVR images (ATmega64 ELF/HEX with a size report, simavr image)
firmware: firmware-avr

#> firmware-avr        the same as firmware
firmware-avr: $(FW_OUT)/atmega64/drl-fw.hex $(FW_OUT)/atmega64/size.txt \
              $(FW_OUT)/atmega128-sim/drl-fw.elf

$(FW_OUT)/atmega64/drl-fw.elf: $(FW_DEPS)
	@mkdir -p $(@D)
	avr-gcc -mmcu=atmega64 $(FW_CFLAGS) $(FW_SRCS) $(FW_LDFLAGS) \
	    -Wl,--section-start=.bootloader=0xFC00 -Wl,-Map=$(@D)/drl-fw.map -o $@

# simavr has no ATmega64: the same sources for an ATmega128 (same peripherals at the same
# addresses for what the firmware uses), boot code at the ATmega128's last 1 KB, and the .mmcu
# section moved out of the way (otherwise simavr loads .data wrongly).
$(FW_OUT)/atmega128-sim/drl-fw.elf: $(FW_DEPS)
	@mkdir -p $(@D)
	avr-gcc -mmcu=atmega128 -DBOARD_SIMAVR -I/usr/include/simavr/avr $(FW_CFLAGS) $(FW_SRCS) \
	    $(FW_LDFLAGS) -Wl,--section-start=.bootloader=0x1FC00 \
	    -Wl,--section-start=.mmcu=0x910000 -o $@

$(FW_OUT)/atmega64/drl-fw.hex: $(FW_OUT)/atmega64/drl-fw.elf
	avr-objcopy -O ihex -R .eeprom -R .fuse -R .lock -R .signature $< $@

$(FW_OUT)/atmega64/size.txt: $(FW_OUT)/atmega64/drl-fw.elf
	@avr-size -A $< > $@.sections
	@awk -v appmax=$(FW_APP_MAX) -v ram=$(FW_RAM) -v stack=$(FW_STACK) ' \
	    $$1 == ".text" { text = $$2 } $$1 == ".data" { data = $$2 } $$1 == ".bss" { bss = $$2 } \
	    $$1 == ".bootloader" { boot = $$2 } \
	    END { flash = text + data; sram = data + bss; \
	      printf "flash_app_bytes %d of %d (%.1f %%)\nflash_boot_bytes %d of 1024\n", flash, appmax, 100 * flash / appmax, boot; \
	      printf "sram_static_bytes %d of %d (%.1f %%), stack reserve %d\n", sram, ram, 100 * sram / ram, stack; \
	      printf "policy_slot_bytes 22528 x 2 (22272 bytes of policy each)\n"; \
	      if (flash > appmax || boot > 1024 || sram > ram - stack) { print "FIRMWARE DOES NOT FIT"; exit 1 } }' \
	    $@.sections > $@.tmp || { cat $@.tmp; rm -f $@.tmp; exit 1; }
	@mv $@.tmp $@
	@cat $@

#> flash               upload a policy over the serial protocol: PORT=/dev/rfcomm0 POLICY=p.pol
flash: build
	@test -n "$(PORT)" -a -n "$(POLICY)" || { echo "usage: make flash PORT=/dev/rfcomm0 POLICY=p.pol"; exit 2; }
	$(BUILD)/bin/drl-flash --port $(PORT) $(POLICY)

ISP      ?= usbasp
ISP_PORT ?= usb
#> flash-isp           bake POLICY=p.pol into the image and write it with avrdude [ISP= ISP_PORT=]
flash-isp: build
	@test -n "$(POLICY)" || { echo "usage: make flash-isp POLICY=p.pol [ISP=usbasp ISP_PORT=usb]"; exit 2; }
	@mkdir -p $(FW_OUT)/atmega64-baked
	$(BUILD)/bin/drl-export --c-source $(FW_OUT)/atmega64-baked/policy.c $(POLICY)
	avr-gcc -mmcu=atmega64 $(FW_CFLAGS) $(FW_SRCS) $(FW_OUT)/atmega64-baked/policy.c $(FW_LDFLAGS) \
	    -Wl,--section-start=.bootloader=0xFC00 -Wl,--section-start=.polslot0=0x4800 -Wl,--undefined=fw_baked_slot0 \
	    -o $(FW_OUT)/atmega64-baked/drl-fw.elf
	avr-objcopy -O ihex -R .eeprom -R .fuse -R .lock -R .signature \
	    $(FW_OUT)/atmega64-baked/drl-fw.elf $(FW_OUT)/atmega64-baked/drl-fw.hex
	avrdude -p m64 -c $(ISP) -P $(ISP_PORT) -U flash:w:$(FW_OUT)/atmega64-baked/drl-fw.hex:i

FUZZ_TIME ?= 300
#> fuzz                libFuzzer run of the frame parser [FUZZ_TIME=300]
fuzz: build
	cmake --build $(BUILD) --target fuzz_proto_parser
	mkdir -p $(BUILD)/fuzz/corpus
	$(BUILD)/bin/fuzz_proto_parser -max_total_time=$(FUZZ_TIME) -max_len=1024 \
	    -print_final_stats=1 $(BUILD)/fuzz/corpus

#> firmware-bench      cycles per decision in simavr (tools/bench.d/40-firmware.sh)
firmware-bench: build firmware
	DRL_BUILD=$(abspath $(BUILD)) tools/bench.d/40-firmware.sh

PROFILE_N ?= 200
#> firmware-profile    where those cycles go: POLICY=p.pol STATES=s.txt [PROFILE_N=200]
firmware-profile: build
	@test -n "$(POLICY)" -a -n "$(STATES)" || { echo "usage: make firmware-profile POLICY=p.pol STATES=states.txt [PROFILE_N=200]  (states: tools/drl_states.py)"; exit 2; }
	DRL_BUILD=$(abspath $(BUILD)) $(PYTHON) tools/avr_profile.py $(POLICY) $(STATES) -n $(PROFILE_N)
