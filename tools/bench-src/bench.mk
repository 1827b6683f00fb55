# make bench's binaries (included by the Makefile; tools/bench builds `bench-build`):
#   build/host/bench-host       timing, the OpenCV chain (where OpenCV 4 is installed), bench.json
#   build/host/bench-count      one stage REPS times (host build of the ARM counter's program)
#   build/arm-linux/bench-count the same, static arm-linux-gnueabihf, counted under qemu-arm
#   build/arm-linux-fwpoints/bench-count  the same with the firmware's point layout
#                               (-DLXG_WIDE_POINTS=0: 16-bit coordinates, point.h), so that the
#                               ARM rows also count what the boards run
#   build/host/icount-plugin.so the QEMU TCG plugin tools/arm-icount uses when given --plugin
# Nothing in `make test` depends on these.
BENCH_SRCS      := tools/bench-src/workload.cpp tools/bench-src/synth.cpp tools/bench-src/report.cpp
BENCH_HOST_OBJS := $(call objs,$(HOST),$(BENCH_SRCS) tools/bench-src/host_main.cpp) $(HOST)/obj/bench-ocv/ocv_chain.o
BENCH_OCV       := $(shell pkg-config --exists opencv4 2>/dev/null && echo yes)

ifeq ($(BENCH_OCV),yes)
BENCH_OCV_FLAGS := -DLXG_BENCH_OPENCV=1 $(patsubst -I%,-isystem %,$(shell pkg-config --cflags opencv4))
BENCH_OCV_LIBS  := $(shell pkg-config --libs-only-L opencv4) -lopencv_imgproc -lopencv_core
endif

# The OpenCV half is compiled apart, with OpenCV's flags (or none: then it is the "n/a" stub).
$(HOST)/obj/bench-ocv/ocv_chain.o: tools/bench-src/ocv_chain.cpp
	@mkdir -p $(@D)
	$(CXX) $(CXXSTD) $(OPT) $(TESTWARN) $(INCS) $(BENCH_OCV_FLAGS) -MMD -MP -c $< -o $@

$(HOST)/bench-host: $(BENCH_HOST_OBJS) $(HOST)/liblxgtools.a $(HOST)/liblxguard.a
	$(CXX) $(OPT) $^ $(BENCH_OCV_LIBS) $(HOST_LIBS) -o $@
$(HOST)/bench-count: $(call objs,$(HOST),tools/bench-src/count_main.cpp tools/bench-src/workload.cpp) $(HOST)/liblxguard.a
	$(CXX) $(OPT) $^ -o $@
# The build the issue asks to count: -O2 -mcpu=cortex-a5 -mfpu=vfpv4-d16 -mfloat-abi=hard -static
# (the ARM flavour's flags; the toolchain's default instruction set, Thumb-2).
# (The simulated HAL too, as the ARM unit tests: the core's node application calls hal::.)
$(ARMT)/bench-count: $(call objs,$(ARMT),tools/bench-src/count_main.cpp tools/bench-src/workload.cpp $(CORE_SRCS) $(HOSTHAL_SRCS))
	$(ARM_CXX) $(ARM_FLAGS) $(ARM_LD) $^ -o $@
ARMF := $(BUILD)/arm-linux-fwpoints
$(eval $(call flavour_rules,$(ARMF),$(ARM_CXX),$(ARM_FLAGS) -Wno-psabi -DLXG_WIDE_POINTS=0))
$(ARMF)/bench-count: $(call objs,$(ARMF),tools/bench-src/count_main.cpp tools/bench-src/workload.cpp $(CORE_SRCS) $(HOSTHAL_SRCS))
	$(ARM_CXX) $(ARM_FLAGS) $(ARM_LD) $^ -o $@
$(HOST)/icount-plugin.so: tools/bench-src/icount_plugin.c
	@mkdir -p $(@D)
	$(CC) -O2 -Wall -Wextra -Werror -shared -fPIC $< -o $@

bench-build: $(HOST)/lxguard $(HOST)/bench-host $(HOST)/bench-count $(ARMT)/bench-count $(ARMF)/bench-count \
             $(HOST)/icount-plugin.so
.PHONY: bench-build

# The same bench-host without OpenCV, for the bench-report suite of `make test` (which must not
# depend on OpenCV): the comparison is the "n/a" stub there.
$(HOST)/obj/bench-stub/ocv_chain.o: tools/bench-src/ocv_chain.cpp
	@mkdir -p $(@D)
	$(CXX) $(CXXSTD) $(OPT) $(TESTWARN) $(INCS) -MMD -MP -c $< -o $@
$(HOST)/bench-host-check: $(filter-out %/ocv_chain.o,$(BENCH_HOST_OBJS)) $(HOST)/obj/bench-stub/ocv_chain.o \
                          $(HOST)/liblxgtools.a $(HOST)/liblxguard.a
	$(CXX) $(OPT) $^ $(HOST_LIBS) -o $@
test-build: $(HOST)/bench-host-check
