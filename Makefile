# lxguard: one plain Makefile for every build. Output goes under build/<board>/.
#
#   make                    host build: core library, the lxguard CLI, the test binaries
#   make test               every test suite (host, ARM under qemu-arm, sanitizers, firmware,
#                           emulator boot, ...); ends with "N passed, N failed"
#   make firmware BOARD=sama5d3|zynq-qemu
#   make demo | bench | clean
#
# New modules need no Makefile edits: src/STAGE/*.cpp is the portable core, tests/test_*.cpp the
# portable unit tests (host, ARM, sanitizers), tests/host/test_*.cpp the host-only tests
# (OpenSSL, files, CLI), tools/lib/*.cpp host tool code shared by the CLI and host tests,
# tools/lxguard/*.cpp the CLI itself.

BOARD ?= host
KNOWN_BOARDS := sama5d3 zynq-qemu

# Plain `make` builds `all` (the host CLI and the test binaries), whatever rule comes first.
.DEFAULT_GOAL := all

BUILD ?= build
SHELL := /bin/bash

# ---------------------------------------------------------------------------------------------
# Sources
CORE_SRCS     := $(sort $(wildcard src/*/*.cpp))
HOSTHAL_SRCS  := $(sort $(wildcard hal/host/*.cpp))
TOOLLIB_SRCS  := $(sort $(wildcard tools/lib/*.cpp tools/lib/*/*.cpp))
CLI_SRCS      := $(sort $(wildcard tools/lxguard/*.cpp))
VIEW_SRCS     := $(sort $(wildcard tools/view/*.cpp))
UNIT_SRCS     := tests/main.cpp $(sort $(wildcard tests/test_*.cpp))
HOSTTEST_SRCS := tests/main.cpp $(sort $(wildcard tests/host/test_*.cpp))
# Board driver code that is portable enough to unit-test on the host against fakes (the Cadence
# GEM driver behind a register-block pointer: tests/test_gem.cpp). Listed by name, not by
# wildcard: the rest of boards/ is bare-metal only.
BOARDTEST_SRCS := boards/common/gem.cpp

# ---------------------------------------------------------------------------------------------
# Flags
CXXSTD   := -std=c++20
WARN     := -Wall -Wextra -Wconversion -Wshadow -Werror
TESTWARN := -Wall -Wextra -Werror -Wno-psabi
INCS     := -Iinclude -I.
DEVFLAGS := -fno-exceptions -fno-rtti
OPT      ?= -O2 -g

CXX       ?= g++
ARM_CXX   := arm-linux-gnueabihf-g++
ARM_FLAGS := -mcpu=cortex-a5 -mfpu=vfpv4-d16 -mfloat-abi=hard
ARM_LD    := -static
QEMU_ARM  := qemu-arm -cpu cortex-a7

HOST_LIBS := -lpcap -lcrypto -lpthread
# lxguard view's web server: Debian's cpp-httplib, a compiled library whose class layout
# depends on the defines its .pc file gives, so its sources get exactly those flags.
HTTPLIB_FLAGS := $(shell pkg-config --cflags cpp-httplib 2>/dev/null)
HTTPLIB_LIBS  := $(or $(shell pkg-config --libs cpp-httplib 2>/dev/null),-lcpp-httplib)

# Compile rules for one flavour of build: $(1) = output dir, $(2) = compiler, $(3) = extra flags.
# Device code (src/) gets the strict device flags; tests and tools get exceptions for Catch2.
define flavour_rules
$(1)/obj/src/%.o: src/%.cpp
	@mkdir -p $$(@D)
	$(2) $(CXXSTD) $(OPT) $(WARN) $(DEVFLAGS) $(INCS) $(3) -MMD -MP -c $$< -o $$@
$(1)/obj/boards/%.o: boards/%.cpp
	@mkdir -p $$(@D)
	$(2) $(CXXSTD) $(OPT) $(WARN) $(DEVFLAGS) $(INCS) $(3) -MMD -MP -c $$< -o $$@
$(1)/obj/hal/%.o: hal/%.cpp
	@mkdir -p $$(@D)
	$(2) $(CXXSTD) $(OPT) $(WARN) $(INCS) $(3) -MMD -MP -c $$< -o $$@
$(1)/obj/tools/%.o: tools/%.cpp
	@mkdir -p $$(@D)
	$(2) $(CXXSTD) $(OPT) $(TESTWARN) $(INCS) $(3) -MMD -MP -c $$< -o $$@
$(1)/obj/tests/%.o: tests/%.cpp
	@mkdir -p $$(@D)
	$(2) $(CXXSTD) $(OPT) $(TESTWARN) $(INCS) $(3) -DLXG_BUILD_DIR='"$(BUILD)"' -MMD -MP -c $$< -o $$@
endef

objs = $(patsubst %.cpp,$(1)/obj/%.o,$(2))

# ---------------------------------------------------------------------------------------------
# Host build
HOST := $(BUILD)/host
$(eval $(call flavour_rules,$(HOST),$(CXX),))

HOST_CORE_OBJS := $(call objs,$(HOST),$(CORE_SRCS) $(HOSTHAL_SRCS))
HOST_TOOL_OBJS := $(call objs,$(HOST),$(TOOLLIB_SRCS))

$(HOST)/liblxguard.a: $(HOST_CORE_OBJS)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^
$(HOST)/liblxgtools.a: $(HOST_TOOL_OBJS)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^ $(if $^,,&& ar rcs $@)

$(HOST)/obj/view/%.o: tools/view/%.cpp
	@mkdir -p $(@D)
	$(CXX) $(CXXSTD) $(OPT) $(TESTWARN) $(INCS) $(HTTPLIB_FLAGS) -MMD -MP -c $< -o $@
$(HOST)/lxguard: $(call objs,$(HOST),$(CLI_SRCS)) $(patsubst tools/view/%.cpp,$(HOST)/obj/view/%.o,$(VIEW_SRCS)) $(HOST)/liblxgtools.a $(HOST)/liblxguard.a
	$(CXX) $(OPT) $^ $(HOST_LIBS) $(HTTPLIB_LIBS) -o $@

# lxguard view's page (tools/view/web) and its npm packages (three.js for the page, puppeteer-core
# for its browser test), installed at build time from tools/view/package-lock.json with `npm ci`
# into $(BUILD)/view-npm, and the page's files gathered in $(HOST)/view-web, next to the binary,
# where `lxguard view` looks for them. The page loads nothing from outside the machine.
VIEW_NPM := $(BUILD)/view-npm
VIEW_WEB := $(HOST)/view-web
VIEW_PAGE_SRCS := $(sort $(wildcard tools/view/web/*))
$(VIEW_NPM)/.installed: tools/view/package.json tools/view/package-lock.json
	@mkdir -p $(@D)
	cp tools/view/package.json tools/view/package-lock.json $(@D)/
	cd $(@D) && npm ci --no-audit --no-fund --loglevel=error
	@touch $@
$(VIEW_WEB)/.built: $(VIEW_NPM)/.installed $(VIEW_PAGE_SRCS)
	@mkdir -p $(@D)
	cp $(VIEW_PAGE_SRCS) $(@D)/
	cp $(VIEW_NPM)/node_modules/three/build/three.module.js $(VIEW_NPM)/node_modules/three/build/three.core.js $(@D)/
	cp $(VIEW_NPM)/node_modules/three/examples/jsm/controls/OrbitControls.js $(VIEW_NPM)/node_modules/three/examples/jsm/controls/TransformControls.js $(@D)/
	cp $(VIEW_NPM)/node_modules/three/LICENSE $(@D)/three-LICENSE.txt
	@touch $@
view-web: $(VIEW_WEB)/.built
.PHONY: view-web
$(HOST)/unit-tests: $(call objs,$(HOST),$(UNIT_SRCS) $(BOARDTEST_SRCS)) $(HOST)/liblxguard.a
	$(CXX) $(OPT) $^ -o $@
$(HOST)/host-tests: $(call objs,$(HOST),$(HOSTTEST_SRCS)) $(HOST)/liblxgtools.a $(HOST)/liblxguard.a
	$(CXX) $(OPT) $^ $(HOST_LIBS) -o $@

# ---------------------------------------------------------------------------------------------
# The same unit tests, cross-built for 32-bit ARM (unsigned char, 32-bit size_t) for qemu-arm.
ARMT := $(BUILD)/arm-linux
$(eval $(call flavour_rules,$(ARMT),$(ARM_CXX),$(ARM_FLAGS) -Wno-psabi))
$(ARMT)/unit-tests: $(call objs,$(ARMT),$(UNIT_SRCS) $(BOARDTEST_SRCS) $(CORE_SRCS) $(HOSTHAL_SRCS))
	$(ARM_CXX) $(ARM_FLAGS) $(ARM_LD) $^ -o $@

# ---------------------------------------------------------------------------------------------
# The same unit tests with AddressSanitizer and UndefinedBehaviorSanitizer.
ASAN := $(BUILD)/asan
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
# GCC 12 reports false maybe-uninitialized warnings inside libstdc++ under the sanitizers.
$(eval $(call flavour_rules,$(ASAN),$(CXX),$(SANFLAGS) -Wno-maybe-uninitialized))
$(ASAN)/unit-tests: $(call objs,$(ASAN),$(UNIT_SRCS) $(BOARDTEST_SRCS) $(CORE_SRCS) $(HOSTHAL_SRCS))
	$(CXX) $(SANFLAGS) $^ -o $@

# ---------------------------------------------------------------------------------------------
# OpenCV reference (tools/opencv-ref): host only, and only where libopencv-dev is installed
# (tools/install-deps --opencv). Nothing else in the build needs OpenCV: the golden files it
# writes are committed, so `make test` checks bit-exactness without it.
#   make opencv-ref    build/host/opencv-ref: golden DIR | verify [CASES] | bench [FRAMES]
#   make golden        rewrite tests/data/golden/*.gold from OpenCV
OPENCV_REF_SRCS := $(sort $(wildcard tools/opencv-ref/*.cpp))
KBENCH_SRCS     := tools/kernel-bench/main.cpp tools/kernel-bench/scene.cpp
ifeq ($(shell pkg-config --exists opencv4 2>/dev/null && echo yes),yes)
OPENCV_FLAGS := $(patsubst -I%,-isystem %,$(shell pkg-config --cflags opencv4))
OPENCV_LIBS  := $(shell pkg-config --libs-only-L opencv4) -lopencv_imgproc -lopencv_core
$(HOST)/obj/opencv-ref/%.o: tools/opencv-ref/%.cpp
	@mkdir -p $(@D)
	$(CXX) $(CXXSTD) $(OPT) $(TESTWARN) $(INCS) $(OPENCV_FLAGS) -MMD -MP -c $< -o $@
$(HOST)/opencv-ref: $(patsubst tools/opencv-ref/%.cpp,$(HOST)/obj/opencv-ref/%.o,$(OPENCV_REF_SRCS)) $(call objs,$(HOST),tools/kernel-bench/scene.cpp) $(HOST)/liblxguard.a
	$(CXX) $(OPT) $^ $(OPENCV_LIBS) -o $@
opencv-ref: $(HOST)/opencv-ref
test-build: $(HOST)/opencv-ref  # for the opencv-verify suite (tools/opencv-ref/verify-suite)
golden: $(HOST)/opencv-ref
	@mkdir -p tests/data/golden
	$(HOST)/opencv-ref golden tests/data/golden
else
opencv-ref golden:
	@echo "opencv-ref: OpenCV 4 is not installed here (tools/install-deps --opencv)" >&2; exit 1
endif
.PHONY: opencv-ref golden

# The same chain without OpenCV (tools/kernel-bench), and its exact instruction count on 32-bit
# ARM under qemu-arm (BOARDS.md):  make kernel-count
$(HOST)/kernel-bench: $(call objs,$(HOST),$(KBENCH_SRCS)) $(HOST)/liblxguard.a
	$(CXX) $(OPT) $^ -o $@
$(ARMT)/kernel-bench: $(call objs,$(ARMT),$(KBENCH_SRCS) $(CORE_SRCS) $(HOSTHAL_SRCS))
	$(ARM_CXX) $(ARM_FLAGS) $(ARM_LD) $^ -o $@
kernel-count: $(HOST)/kernel-bench $(ARMT)/kernel-bench
	@tools/kernel-bench/count-arm-instructions $(BUILD)
.PHONY: kernel-count

# Fuzzing: make fuzz (rules in tests/fuzz/fuzz.mk)
include tests/fuzz/fuzz.mk

# ---------------------------------------------------------------------------------------------
# Firmware: make firmware BOARD=sama5d3|zynq-qemu (rules in boards/firmware.mk)
include boards/firmware.mk

# ---------------------------------------------------------------------------------------------
# make bench's binaries (rules in tools/bench-src/bench.mk; tools/bench builds them)
include tools/bench-src/bench.mk

# ---------------------------------------------------------------------------------------------
# Top-level targets
.PHONY: all host deps test test-build demo bench clean firmware

all: host view-web
host: $(HOST)/lxguard $(HOST)/unit-tests $(HOST)/host-tests

deps:
	@tools/install-deps

# Everything `make test` runs, built first (in parallel where make -j allows).
test-build: host view-web $(ARMT)/unit-tests $(ASAN)/unit-tests
	@$(MAKE) --no-print-directory firmware BOARD=sama5d3
	@$(MAKE) --no-print-directory firmware BOARD=zynq-qemu

# Each suite is run by tools/run-suite, which records its counts; the last line totals them.
# Suites are listed in tests/suites.txt (one "name  command" per line) so that later work adds
# a suite by adding a line, and every suite runs even when an earlier one fails.
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
test: deps
	@$(MAKE) --no-print-directory -j$(JOBS) test-build
	@BUILD=$(BUILD) tools/run-suites tests/suites.txt

# The demo needs the CLI only (not the test binaries), built in parallel.
demo: deps
	@$(MAKE) --no-print-directory -j$(JOBS) $(HOST)/lxguard
	@BUILD=$(BUILD) tools/demo

bench: deps
	@tools/bench

clean:
	rm -rf $(BUILD)

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
