# Fuzzing (libFuzzer + ASan + UBSan, clang): tests/fuzz/fuzz_ingest.cpp over capture, net, vlp16
# and sweep. Included from the Makefile.
#   make fuzz [FUZZ_SECONDS=600]   build, write the seed corpus from ../shared/data, and fuzz
#   tests/fuzz/smoke.sh            the bounded smoke run listed in tests/suites.txt
# clang's default constexpr step limit is too small for the 45000-entry sine table in geom.cpp.
FUZZ_DIR     := $(BUILD)/fuzz
FUZZ_CXX     := clang++
FUZZ_FLAGS   := -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
                -fconstexpr-steps=100000000 $(INCS)
FUZZ_CORE    := src/ingest/capture.cpp src/ingest/geom.cpp src/ingest/net.cpp src/base/status.cpp src/ingest/sweep.cpp src/ingest/vlp16.cpp
FUZZ_SECONDS ?= 600

$(FUZZ_DIR)/fuzz_ingest: tests/fuzz/fuzz_ingest.cpp $(FUZZ_CORE) $(wildcard include/lxguard/*/*.h)
	@mkdir -p $(@D)
	$(FUZZ_CXX) $(FUZZ_FLAGS) tests/fuzz/fuzz_ingest.cpp $(FUZZ_CORE) -o $@
$(FUZZ_DIR)/make_seeds: tests/fuzz/make_seeds.cpp tests/support/lidar_test_data.h src/ingest/capture.cpp src/ingest/net.cpp
	@mkdir -p $(@D)
	$(CXX) $(CXXSTD) -O1 $(INCS) tests/fuzz/make_seeds.cpp src/ingest/capture.cpp src/ingest/net.cpp src/base/status.cpp -o $@
$(FUZZ_DIR)/seeds/.done: $(FUZZ_DIR)/make_seeds
	@rm -rf $(FUZZ_DIR)/seeds && mkdir -p $(FUZZ_DIR)/seeds
	$(FUZZ_DIR)/make_seeds $(FUZZ_DIR)/seeds && touch $@

.PHONY: fuzz fuzz-build
fuzz-build: $(FUZZ_DIR)/fuzz_ingest $(FUZZ_DIR)/seeds/.done
fuzz: fuzz-build
	@mkdir -p $(FUZZ_DIR)/corpus
	$(FUZZ_DIR)/fuzz_ingest -max_total_time=$(FUZZ_SECONDS) -max_len=16384 -print_final_stats=1 \
	  $(FUZZ_DIR)/corpus $(FUZZ_DIR)/seeds

# `make test` builds the smoke suite's fuzzer too.
test-build: fuzz-build
