# stabnet: the two commands that do everything on a fresh Debian 12 machine.
#   make demo   install dependencies, build, run the published experiment end to end (stabnet run)
#   make test   install dependencies, build (normal and ASan+UBSan), run every test
JOBS ?= $(shell nproc)
BUILD ?= build
ASAN_BUILD ?= build-asan
DEMO_OUT ?= out/demo

.PHONY: all deps build build-app build-asan demo test bench clean

all: build

deps:
	@scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j$(JOBS)

# The command line only (no tests, no benchmarks): what the demo needs.
build-app: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j$(JOBS) --target stabnet

build-asan: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTABNET_SANITIZE=ON
	cmake --build $(ASAN_BUILD) -j$(JOBS) --target stabnet_unit_tests

demo: build-app
	./$(BUILD)/stabnet run --out $(DEMO_OUT)
	@echo "demo: the report is $(DEMO_OUT)/report.html ($(DEMO_OUT)/report.md)"

test: build build-asan
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)
	@echo "== unit tests under AddressSanitizer + UndefinedBehaviorSanitizer =="
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ./$(ASAN_BUILD)/tests/stabnet_unit_tests --gtest_brief=1

bench: build
	./$(BUILD)/stabnet_plant_bench
	./$(BUILD)/stabnet_ann_bench

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) out
