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
#   make help      every target, one line each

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
            libopencv-dev libjpeg62-turbo-dev zlib1g-dev clang libclang-rt-14-dev iproute2 util-linux \
            python3 python3-venv valgrind xvfb xdotool

.PHONY: all deps deps-apt deps-py deps-java build build-asan build-valgrind java spy test \
        test-c test-py test-py-asan test-slurm train bench valgrind reproduce-mcar3d reproduce-ballpush clean \
        distclean help


# `make help` prints every "#> target  text" line of this file and of mk/*.mk, in order: each
# target of .PHONY has one (tests/py/test_make_help.py checks it).
#> all                 the same as build
all: build

#> help                this list
help:
	@echo "usage: make TARGET [VAR=value ...]   (programs land in $(BUILD)/bin/)"
	@awk '/^#> / { sub(/^#> /, ""); print "  make " $$0 }' Makefile $(sort $(wildcard mk/*.mk))

#> deps                Debian and Python packages (idempotent; apt-get only when missing)
deps: deps-apt deps-py

#> deps-apt            only the Debian packages of APT_PKGS

deps-apt:
	@sh tools/deps_apt.sh deps $(APT_PKGS)

# The venv is made once; pip runs again only when requirements.txt is newer than the stamp.
$(VENV)/bin/python:
	@test -x $(SYSPYTHON) || { echo "deps: $(SYSPYTHON) missing: run 'make deps-apt' (python3, python3-venv)" >&2; exit 1; }
	$(SYSPYTHON) -m venv $(VENV)

$(VENV)/.requirements.stamp: requirements.txt | $(VENV)/bin/python
	$(PYTHON) -m pip install -q --disable-pip-version-check -r requirements.txt
	@touch $@

# The package decrl (pyproject.toml) is installed editable: its Python modules are read from
# python/decrl/, its extension module is compiled by CMake into build/python/ and installed
# again whenever a C source it is built from changes.
PKG_SRCS := pyproject.toml CMakeLists.txt $(shell find python sim host/rl host/train host/cli lcmtypes \
              -name '*.[ch]' -o -name '*.cpp' -o -name '*.lcm' -o -name 'CMakeLists.txt' 2>/dev/null)
$(VENV)/.package.stamp: $(VENV)/.requirements.stamp $(PKG_SRCS)
	$(PYTHON) -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps -e .
	@touch $@

# make bench's own Python packages (Gymnasium's Box2D environments to compare with)
$(VENV)/.bench.stamp: requirements-bench.txt $(VENV)/.requirements.stamp
	$(PYTHON) -m pip install -q --disable-pip-version-check -r requirements-bench.txt
	@touch $@

#> deps-py             only the Python virtual environment .venv: requirements.txt and the package decrl
deps-py: deps-apt
	@$(MAKE) --no-print-directory $(VENV)/.package.stamp
	@echo "deps: Python packages present in $(VENV) (requirements.txt, decrl)"

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

#> build               build everything (Release) into build/ (Java types only with make java)
build: $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

$(ASAN)/build.ninja:
	cmake -S . -B $(ASAN) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DDRL_SANITIZE=ON

#> build-asan          the Debug build with AddressSanitizer and UBSan into build-asan/
build-asan: $(ASAN)/build.ninja
	cmake --build $(ASAN) -j $(JOBS)

# Sanitizer reports are errors with their own exit codes (tests/CMakeLists.txt sets the same
# for CTest).
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:exitcode=86:strict_string_checks=1 \
           UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=87 LSAN_OPTIONS=exitcode=88

#> test                deps + build + every test in build/ and in build-asan/ (ASan/UBSan)
test: deps
	$(MAKE) --no-print-directory test-c test-py

#> test-c              only the CTest tests (both trees)
test-c: build build-asan
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	ctest --test-dir $(ASAN) --output-on-failure -j $(JOBS)

#> test-py             only the Python tests (tests/py), against build/, on JOBS workers
test-py: build
	DRL_BUILD=$(abspath $(BUILD)) $(PYTHON) -m pytest -q -n $(JOBS) tests/py

# The tests of drl-sweep's slurm backend bring up a one-node cluster each (tools/slurm-local.sh,
# in a private network namespace): a minute or two, so they are a target of their own.
#> test-slurm          the Slurm backend's tests on a local one-node cluster (installs Slurm)
test-slurm: deps deps-slurm build
	DRL_TEST_SLURM=1 DRL_BUILD=$(abspath $(BUILD)) $(PYTHON) -m pytest -q tests/py/test_slurm.py \
	    tests/py/test_optimize.py -k slurm

# The Python tests start the programs hundreds of times; against the sanitizer tree they take
# longer than the rest of `make test` together, so they are a target of their own (the CTest
# suite, programs and command-line tests included, already runs in build-asan/ in make test).
#> test-py-asan        the Python tests against build-asan/ (ASan/UBSan programs)
test-py-asan: deps build-asan
	$(SAN_ENV) DRL_BUILD=$(abspath $(ASAN)) $(PYTHON) -m pytest -q -n $(JOBS) tests/py

# valgrind runs the programs of a DRL_NATIVE=OFF build through wrappers (tools/valgrind_bin.sh),
# and the program-level tests use those: memcheck errors and definite leaks fail them.
$(VALGRIND_BUILD)/build.ninja:
	cmake -S . -B $(VALGRIND_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDRL_NATIVE=OFF

#> build-valgrind      the DRL_NATIVE=OFF build (no -march=native) valgrind can run, into build-valgrind/
build-valgrind: $(VALGRIND_BUILD)/build.ninja
	cmake --build $(VALGRIND_BUILD) -j $(JOBS)

# The command-line tests (arguments, help, errors; not the trainings, which valgrind
# makes a hundred times slower, nor the signal tests, which expect a reply within 0.5 s) and
# the robot emulator driven by drl-flash.
VG_TESTS ?= tests/py/test_drl_train.py tests/py/test_link_cli.py
VG_SELECT ?= not jobs and not contents and not index and not killed and not signal
#> valgrind            the command-line tests under valgrind (memcheck), in build-valgrind/
valgrind: deps
	$(MAKE) --no-print-directory build-valgrind
	tools/valgrind_bin.sh $(abspath $(VALGRIND_BUILD)) $(abspath $(VALGRIND_BUILD))/valgrind
	DRL_BUILD=$(abspath $(VALGRIND_BUILD))/valgrind $(PYTHON) -m pytest -q $(VG_TESTS) -k "$(VG_SELECT)"
	bash tests/firmware/emu_cli.sh $(abspath $(VALGRIND_BUILD))/valgrind/bin \
	    $(abspath $(VALGRIND_BUILD))/valgrind/work/emu

#> train               deps + build + the paper's experiments into results/ (mcar3d, ballpush)
train: deps
	$(MAKE) --no-print-directory build
	$(MAKE) --no-print-directory reproduce-mcar3d reproduce-ballpush

# SEEDS=N: seeds 1..N (N 25-run experiments per scheme; 24 compares with the authors' 24 saved
# runs over many draws), pooled into results/mcar3d/table2-pooled.md; default seeds 1-4.
SEEDS ?=
#> reproduce-mcar3d    the 3-D mountain car experiment only (results/mcar3d; SEEDS=24 for 24 seeds)
reproduce-mcar3d: build
	$(if $(SEEDS),$(if $(shell [ "$(SEEDS)" -ge 1 ] 2>/dev/null && echo ok),,$(error SEEDS=$(SEEDS): give a number of seeds, an integer >= 1)))
	DRL_BUILD=$(abspath $(BUILD)) $(if $(SEEDS),MCAR3D_EXTRA_SEEDS="$(shell seq 2 $(SEEDS))") \
	    tools/reproduce_mcar3d.sh $(RESULTS)/mcar3d

# PRESET=authors: the authors' code conventions, into results/ballpush-authors/ (table3.md there
# sets its numbers beside the paper preset's results/ballpush/).
PRESET ?= paper
#> reproduce-ballpush  the ball-pushing experiment only (results/ballpush)
reproduce-ballpush: build
	DRL_BUILD=$(abspath $(BUILD)) PRESET=$(PRESET) tools/reproduce_ballpush.sh \
	    $(RESULTS)/ballpush$(if $(filter-out paper,$(PRESET)),-$(PRESET))

#> bench               speed figures (tools/bench.sh: every script of tools/bench.d)
bench: deps $(VENV)/.bench.stamp
	$(MAKE) --no-print-directory build
	DRL_BUILD=$(abspath $(BUILD)) tools/bench.sh

#> clean               remove the build trees (results/ and .venv stay)
clean:
	rm -rf $(BUILD) $(ASAN) $(VALGRIND_BUILD)

#> distclean           clean, and remove .venv
distclean: clean
	rm -rf $(VENV)

# lcm-spy on the project's messages. Java is not needed by the rest of the build, so its
# packages come only with deps-java, and the Java types only with `make java` (CMake option
# DRL_JAVA=ON, which then requires javac and lcm.jar).
JAVA_PKGS := default-jdk-headless liblcm-java libjchart2d-java
LCM_JAR   ?= /usr/share/java/lcm.jar
SPY_URL   ?=

#> deps-java           the Java packages for lcm-spy (JDK, liblcm-java, libjchart2d-java)
deps-java:
	@sh tools/deps_apt.sh deps-java $(JAVA_PKGS)

#> java                the Java message types: build/lcmtypes/drl_types.jar (lcm-gen -j, javac)
java: deps-java $(BUILD)/build.ninja
	cmake -S . -B $(BUILD) -DDRL_JAVA=ON > /dev/null
	cmake --build $(BUILD) --target drl_types_jar

#> spy                 lcm-spy decoding the drl types [SPY_URL=udpm://... or file://LOG]
spy: java
	@test -n "$$DISPLAY" || { echo "make spy: lcm-spy is a window and there is no DISPLAY (headless: xvfb-run make spy ..., Debian package xvfb)" >&2; exit 2; }
	java -Djava.net.preferIPv4Stack=true -Xmx256m \
	    -cp $(LCM_JAR):/usr/share/java/jchart2d.jar:$(abspath $(BUILD))/lcmtypes/drl_types.jar \
	    lcm.spy.Spy $(if $(SPY_URL),--lcm-url=$(SPY_URL))

# Parts add their own targets and Debian packages in mk/*.mk (firmware, fuzz, hil, ...).
-include mk/*.mk
