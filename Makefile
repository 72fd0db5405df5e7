# rsp top-level driver. Everything real lives in CMake (build/); this file only
# sequences the steps a person or CI runs. See README.md.
BUILD      ?= build
ASAN_BUILD ?= build-asan
FUZZ_BUILD ?= build-fuzz
TABLES_DIR ?= tables/default
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_ARGS ?=
BENCH_DAEMON_SECONDS ?= 60

.PHONY: all build deps configure test test-asan fuzz bench bench-soak tables demo clean

all: build

deps:
	@scripts/install-deps.sh

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

configure: $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: deps
	$(MAKE) build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900

# Unit tests once more under AddressSanitizer + UBSan (CI runs this after `make test`), optimised
# (-O2 -g, frame pointers kept): the sanitizers see the same code paths, and the planners' tests run
# 3-5x faster than at -O0.
test-asan: deps
	cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRSP_SANITIZE=ON $(CMAKE_ARGS)
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) -L unit --timeout 1800

# libFuzzer target for the table loader; FUZZ_SECONDS bounds the run.
FUZZ_SECONDS ?= 30
fuzz: deps
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DRSP_FUZZ=ON $(CMAKE_ARGS)
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_table_loader
	scripts/run-fuzz.sh $(FUZZ_BUILD)/test/fuzz_table_loader $(FUZZ_SECONDS)

bench: build
	@for b in $(BUILD)/bench/bench_*; do echo "== $$b"; $$b || exit 1; done
	@echo "== Fig. 12 sweep (rsp-figures compare: both gaits planned at each limit; CSV + PNG in $(BUILD)/bench-figures)"
	@$(BUILD)/tools/rsp-figures compare --tables $(TABLES_DIR) --out $(BUILD)/bench-figures
	@echo "== physics (scripts/bench-physics.sh: rsp-sim-robot --replay, MuJoCo at 1 kHz)"
	@scripts/bench-physics.sh $(BUILD) $(TABLES_DIR)
	@echo "== rspd (scripts/bench-daemon.sh: private network namespace, $(BENCH_DAEMON_SECONDS) s stream)"
	@scripts/bench-daemon.sh $(BUILD) $(TABLES_DIR) $(BENCH_DAEMON_SECONDS)

# rspd under back-to-back requests for BENCH_SOAK_SECONDS (default 10 minutes):
# missed deadlines, wake-up latency, peak memory (scripts/bench-soak.sh).
BENCH_SOAK_SECONDS ?= 600
bench-soak: build
	@scripts/bench-soak.sh $(BUILD) $(TABLES_DIR) $(BENCH_SOAK_SECONDS)

tables: build
	scripts/make-tables.sh $(BUILD) $(TABLES_DIR)

demo: deps
	$(MAKE) build
	$(MAKE) tables
	scripts/demo.sh $(BUILD) $(TABLES_DIR)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD)
