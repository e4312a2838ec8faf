# Thin front door: every build rule lives in CMake (CMakeLists.txt, and firmware/CMakeLists.txt
# for the AVR images, cmake/avr-gcc.cmake); this file installs dependencies, configures the
# build trees and delegates to CMake, CTest, pytest and the tools/ scripts. Programs land in
# build/bin/.
#
#   make deps      install Debian and Python packages (idempotent; apt-get only when missing)
#   make           build everything (Release, and the AVR images) into build/
#   make test      deps + build + the whole CTest suite twice (Release; ASan/UBSan in
#                  build-asan/) + the Python tests against both trees
#   make valgrind  the program-level tests under valgrind (memcheck) in build-valgrind/
#                  (DRL_NATIVE=OFF: no -march=native, whose AVX-512 valgrind cannot run)
#   make train     deps + build + the paper's experiments into results/ (mcar3d, ballpush)
#   make bench     speed figures (steps/s per scheme, wall time of the mcar3d experiment)
#   make clean     remove build trees (results/ stays)

SHELL     := /bin/bash
BUILD     ?= build
ASAN      ?= build-asan
VALGRIND_BUILD ?= build-valgrind
JOBS      ?= $(shell nproc)
# Python runs from a virtual environment that `make deps` creates with Debian's own python3
# (Debian 12's python3 is "externally managed", PEP 668: pip refuses to install outside a venv).
VENV      ?= .venv
SYSPYTHON ?= /usr/bin/python3
PYTHON    := $(abspath $(VENV))/bin/python
export DRL_PYTHON := $(PYTHON)
RESULTS   ?= results

# Debian packages, and why each is here (README.md says the same in prose).
APT_PKGS := cmake ninja-build gcc g++ pkg-config \
            liblcm-dev liblcm-bin libglib2.0-dev \
            libbox2d-dev libcmocka-dev \
            gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev avrdude \
            libopencv-dev zlib1g-dev clang libclang-rt-14-dev iproute2 util-linux \
            python3 python3-venv valgrind

.PHONY: all deps deps-apt deps-py build build-asan build-valgrind test test-c test-py train \
        bench valgrind reproduce-mcar3d reproduce-ballpush clean distclean help

all: build

help:
	@sed -n '1,/^$$/p' Makefile

deps: deps-apt deps-py

deps-apt:
	@missing=$$(for p in $(APT_PKGS); do \
	    dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	    echo "deps: installing Debian packages:" $$missing; \
	    export DEBIAN_FRONTEND=noninteractive; \
	    apt-get update -qq && apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "deps: Debian packages present"; fi

# The venv is made once; pip runs again only when requirements.txt is newer than the stamp.
$(VENV)/bin/python:
	@test -x $(SYSPYTHON) || { echo "deps: $(SYSPYTHON) missing: run 'make deps-apt' (python3, python3-venv)" >&2; exit 1; }
	$(SYSPYTHON) -m venv $(VENV)

$(VENV)/.requirements.stamp: requirements.txt | $(VENV)/bin/python
	$(PYTHON) -m pip install -q --disable-pip-version-check -r requirements.txt
	@touch $@

deps-py: deps-apt
	@$(MAKE) --no-print-directory $(VENV)/.requirements.stamp
	@echo "deps: Python packages present in $(VENV) (requirements.txt)"

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

build: $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

$(ASAN)/build.ninja:
	cmake -S . -B $(ASAN) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DDRL_SANITIZE=ON

build-asan: $(ASAN)/build.ninja
	cmake --build $(ASAN) -j $(JOBS)

# Sanitizer reports are errors with their own exit codes (tests/CMakeLists.txt sets the same
# for CTest).
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:exitcode=86:strict_string_checks=1 \
           UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=87 LSAN_OPTIONS=exitcode=88

test: deps
	$(MAKE) --no-print-directory test-c test-py

test-c: build build-asan
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	ctest --test-dir $(ASAN) --output-on-failure -j $(JOBS)

test-py: build build-asan
	DRL_BUILD=$(abspath $(BUILD)) $(PYTHON) -m pytest -q tests/py
	$(SAN_ENV) DRL_BUILD=$(abspath $(ASAN)) $(PYTHON) -m pytest -q tests/py

# valgrind runs the programs of a DRL_NATIVE=OFF build through wrappers (tools/valgrind_bin.sh),
# and the program-level tests use those: memcheck errors and definite leaks fail them.
$(VALGRIND_BUILD)/build.ninja:
	cmake -S . -B $(VALGRIND_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDRL_NATIVE=OFF

build-valgrind: $(VALGRIND_BUILD)/build.ninja
	cmake --build $(VALGRIND_BUILD) -j $(JOBS)

# The command-line tests (arguments, help, errors; not the trainings, which valgrind
# makes a hundred times slower, nor the signal tests, which expect a reply within 0.5 s) and
# the robot emulator driven by drl-flash.
VG_TESTS ?= tests/py/test_drl_train.py tests/py/test_link_cli.py
VG_SELECT ?= not jobs and not contents and not index and not killed and not signal
valgrind: deps
	$(MAKE) --no-print-directory build-valgrind
	tools/valgrind_bin.sh $(abspath $(VALGRIND_BUILD)) $(abspath $(VALGRIND_BUILD))/valgrind
	DRL_BUILD=$(abspath $(VALGRIND_BUILD))/valgrind $(PYTHON) -m pytest -q $(VG_TESTS) -k "$(VG_SELECT)"
	bash tests/firmware/emu_cli.sh $(abspath $(VALGRIND_BUILD))/valgrind/bin \
	    $(abspath $(VALGRIND_BUILD))/valgrind/work/emu

train: deps
	$(MAKE) --no-print-directory build
	$(MAKE) --no-print-directory reproduce-mcar3d reproduce-ballpush

reproduce-mcar3d: build
	DRL_BUILD=$(abspath $(BUILD)) tools/reproduce_mcar3d.sh $(RESULTS)/mcar3d

# PRESET=authors: the authors' code conventions, into results/ballpush-authors/ (table3.md there
# sets its numbers beside the paper preset's results/ballpush/).
PRESET ?= paper
reproduce-ballpush: build
	DRL_BUILD=$(abspath $(BUILD)) PRESET=$(PRESET) tools/reproduce_ballpush.sh \
	    $(RESULTS)/ballpush$(if $(filter-out paper,$(PRESET)),-$(PRESET))

bench: deps
	$(MAKE) --no-print-directory build
	DRL_BUILD=$(abspath $(BUILD)) tools/bench.sh

clean:
	rm -rf $(BUILD) $(ASAN) $(VALGRIND_BUILD)

distclean: clean
	rm -rf $(VENV)

# Parts add their own targets and Debian packages in mk/*.mk (firmware, fuzz, hil, ...).
-include mk/*.mk
