# Two entry points for a fresh Debian 12 machine: `make run` and `make test`.
# Both install what they need first and are safe to repeat.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)

.PHONY: deps configure build run test bench soak clean

deps:
	@scripts/install-deps

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) > $(BUILD_DIR).configure.log 2>&1 || (cat $(BUILD_DIR).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

run: build
	@$(BUILD_DIR)/apps/spacehil run --out out
	@$(BUILD_DIR)/apps/spacehil report out/paper.h5 --out out/report

test: build
	@ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

bench: build
	@$(BUILD_DIR)/bench/spacehil_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

# Not part of `make test`: an hour at 1 kHz in real time over FRI loopback (scripts/soak-test;
# SOAK_ARGS="--duration 300" for a short one).
soak: build
	@scripts/soak-test --build $(BUILD_DIR) $(SOAK_ARGS)

clean:
	@rm -rf $(BUILD_DIR) $(BUILD_DIR).configure.log
