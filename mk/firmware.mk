# Robot firmware: AVR images, size report, flashing, fuzzing. Front doors only: the build rules
# are in firmware/CMakeLists.txt.
#
#   make firmware                       build/firmware/atmega64/ (ELF, HEX, map, size.txt) and the
#                                       simavr image build/firmware/atmega128-sim/; fails if flash
#                                       or static RAM exceed the chip (also part of `make`)
#   make flash PORT=/dev/rfcomm0 POLICY=p.pol   upload a policy over the serial protocol, verify
#   make flash-isp POLICY=p.pol [ISP=usbasp ISP_PORT=usb]   bake the policy into slot 0 and
#                                       write the whole image with avrdude (fuses unchanged:
#                                       BOOTRST unprogrammed, boot lock bits open for SPM)
#   make fuzz [FUZZ_TIME=300]           libFuzzer runs (clang): the frame parser, then
#                                       tests/fuzz/run_fuzz.sh: policy checks, store, .qtab
#   make firmware-bench                 cycles per decision in simavr (tools/bench.d/40-firmware.sh)
#   make firmware-profile POLICY=p.pol STATES=s.txt [PROFILE_N=200]
#                                       where those cycles go, by function and source line
#                                       (drl-avr-profile, drl-avrprof)

# Debian packages: gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev avrdude clang
# libclang-rt-14-dev, all already in the Makefile's APT_PKGS.

.PHONY: firmware firmware-avr flash flash-isp fuzz firmware-bench firmware-profile

# The images are CMake targets (firmware/CMakeLists.txt configured with cmake/avr-gcc.cmake, an
# ExternalProject of the main build): the flags, the sources and the size check live there.
FW_OUT       := $(BUILD)/firmware
AVR_CMAKE    := cmake -G Ninja -DCMAKE_TOOLCHAIN_FILE=$(abspath cmake/avr-gcc.cmake)

#> firmware            the AVR images (ATmega64 ELF/HEX with a size report, simavr image)
firmware: firmware-avr

#> firmware-avr        the same as firmware
firmware-avr: $(BUILD)/build.ninja
	cmake --build $(BUILD) --target drl_fw_avr
	@cat $(FW_OUT)/atmega64/size.txt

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
	$(AVR_CMAKE) -S firmware -B $(BUILD)/firmware-baked -DDRL_FW_OUT=$(abspath $(FW_OUT)) \
	    -DDRL_FW_BAKED_POLICY=$(abspath $(FW_OUT))/atmega64-baked/policy.c
	cmake --build $(BUILD)/firmware-baked --target drl-fw-baked-post
	avrdude -p m64 -c $(ISP) -P $(ISP_PORT) -U flash:w:$(FW_OUT)/atmega64-baked/drl-fw.hex:i

FUZZ_TIME ?= 300
#> fuzz                libFuzzer runs: frame parser, policy checks, store, .qtab reader [FUZZ_TIME=300 each]
fuzz: build
	cmake --build $(BUILD) --target fuzz_proto_parser fuzz_qeval_open fuzz_store fuzz_qtab
	mkdir -p $(BUILD)/fuzz/corpus
	$(BUILD)/bin/fuzz_proto_parser -max_total_time=$(FUZZ_TIME) -max_len=1024 \
	    -print_final_stats=1 $(BUILD)/fuzz/corpus
	bash tests/fuzz/run_fuzz.sh $(abspath $(BUILD))/bin $(BUILD)/fuzz/policies $(FUZZ_TIME)

#> firmware-bench      cycles per decision in simavr (tools/bench.d/40-firmware.sh)
firmware-bench: build firmware
	DRL_BUILD=$(abspath $(BUILD)) tools/bench.d/40-firmware.sh

PROFILE_N ?= 200
#> firmware-profile    where those cycles go: POLICY=p.pol STATES=s.txt [PROFILE_N=200]
firmware-profile: build
	@test -n "$(POLICY)" -a -n "$(STATES)" || { echo "usage: make firmware-profile POLICY=p.pol STATES=states.txt [PROFILE_N=200]  (states: drl-states)"; exit 2; }
	DRL_BUILD=$(abspath $(BUILD)) $(PYTHON) -m decrl.tools.avr_profile $(POLICY) $(STATES) -n $(PROFILE_N)
