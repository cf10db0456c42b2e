# stabnet: the two commands that do everything on a fresh Debian 12 machine.
#   make demo   install dependencies, build, run the published experiment end to end (stabnet run)
#   make test   install dependencies, build (normal and ASan+UBSan), run every test
JOBS ?= $(shell nproc)
BUILD ?= build
ASAN_BUILD ?= build-asan
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 40
DEMO_OUT ?= out/demo

.PHONY: all deps build build-app build-asan build-fuzz fuzz demo test bench clean

# Ninja schedules single object files across library boundaries (the Makefile
# generator waits for each library before starting the next one), which on
# 2 cores builds the app in about 0.7 of the time (docs/PERFORMANCE.md).
# A build folder configured earlier with another generator is reconfigured.
define configure
	@if [ -f $(1)/CMakeCache.txt ] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$$' $(1)/CMakeCache.txt; then \
	  echo "$(1): configured with another CMake generator, reconfiguring with Ninja"; \
	  rm -rf $(1)/CMakeCache.txt $(1)/CMakeFiles; fi
	cmake -G Ninja -S . -B $(1) $(2)
endef

all: build

deps:
	@scripts/install-deps.sh

build: deps
	$(call configure,$(BUILD),-DCMAKE_BUILD_TYPE=Release)
	cmake --build $(BUILD) -j$(JOBS)

# The command line only (no tests, no benchmarks): what the demo needs.
build-app: deps
	$(call configure,$(BUILD),-DCMAKE_BUILD_TYPE=Release)
	cmake --build $(BUILD) -j$(JOBS) --target stabnet

# Not a unity build: here every file is compiled on its own as well.
build-asan: deps
	$(call configure,$(ASAN_BUILD),-DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTABNET_SANITIZE=ON -DSTABNET_UNITY=OFF)
	cmake --build $(ASAN_BUILD) -j$(JOBS) --target stabnet_unit_tests stabnet

# The loaders' libFuzzer targets (fuzz/): clang, coverage, ASan + UBSan.
build-fuzz: deps
	$(call configure,$(FUZZ_BUILD),-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DSTABNET_FUZZ=ON -DSTABNET_BUILD_BENCH=OFF)
	cmake --build $(FUZZ_BUILD) -j$(JOBS) --target stabnet_fuzz_scenario stabnet_fuzz_model stabnet_fuzz_dataset_csv

# Each target FUZZ_SECONDS on a seed corpus of the shipped files.
fuzz: build build-fuzz
	tests/fuzz/run_fuzzers.sh $(FUZZ_BUILD) ./$(BUILD)/stabnet . $(FUZZ_SECONDS)

demo: build-app
	./$(BUILD)/stabnet run --out $(DEMO_OUT)
	@echo "demo: the report is $(DEMO_OUT)/report.html ($(DEMO_OUT)/report.md)"

test: build build-asan build-fuzz
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)
	@echo "== unit tests under AddressSanitizer + UndefinedBehaviorSanitizer =="
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ./$(ASAN_BUILD)/tests/stabnet_unit_tests --gtest_brief=1
	@echo "== a 1,000,000-step lockstep over DDS under ASan + LSan: no report, no growth of resident memory =="
	tests/services/soak_asan_test.sh ./$(ASAN_BUILD)/stabnet
	@echo "== the loaders under libFuzzer ($(FUZZ_SECONDS) s each) =="
	tests/fuzz/run_fuzzers.sh $(FUZZ_BUILD) ./$(BUILD)/stabnet . $(FUZZ_SECONDS)

bench: build
	@scripts/install-deps.sh --bench
	./$(BUILD)/stabnet_plant_bench
	./$(BUILD)/stabnet_ann_bench
	bench/identifier_vs_sklearn.py --stabnet ./$(BUILD)/stabnet
	./$(BUILD)/stabnet_step_types_bench
	./$(BUILD)/stabnet bench cosim

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) out
