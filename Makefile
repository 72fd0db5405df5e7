# rsp top-level driver. Everything real lives in CMake (build/); this file only
# sequences the steps a person or CI runs. See README.md.
BUILD      ?= build
ASAN_BUILD ?= build-asan
FUZZ_BUILD ?= build-fuzz
TSAN_BUILD ?= build-tsan
TABLES_DIR ?= tables/default
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_ARGS ?=
BENCH_DAEMON_SECONDS ?= 60
BENCH_FUZZ_SECONDS ?= 10

.PHONY: all build deps configure test test-asan test-tsan fuzz fuzz-build fuzz-long fuzz-corpus bench bench-soak tables demo clean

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

# libFuzzer targets (test/fuzz/, docs/testing.md), built with clang at -O2 with ASan + UBSan in
# $(FUZZ_BUILD). `make fuzz` runs each for FUZZ_SECONDS (CI), `make fuzz-long` each for FUZZ_RUNS
# executions; both print executions and exec/s per target and fail on any crash or broken invariant,
# after trying every target. `make fuzz-corpus` regenerates the checked-in seed corpora.
FUZZ_TARGETS ?= fuzz_request fuzz_robot_state fuzz_config fuzz_ik_table fuzz_vi_table fuzz_table_loader
FUZZ_SECONDS ?= 25
FUZZ_RUNS ?= 10000000
fuzz-build: deps
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRSP_FUZZ=ON $(CMAKE_ARGS)
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_all

fuzz: fuzz-build
	@fail=0; for t in $(FUZZ_TARGETS); do \
	  scripts/run-fuzz.sh --seconds $(FUZZ_SECONDS) $(FUZZ_BUILD)/test/$$t test/fuzz/corpus/$$t || fail=1; \
	done; exit $$fail

fuzz-long: fuzz-build
	@fail=0; for t in $(FUZZ_TARGETS); do \
	  scripts/run-fuzz.sh --runs $(FUZZ_RUNS) $(FUZZ_BUILD)/test/$$t test/fuzz/corpus/$$t || fail=1; \
	done; exit $$fail

fuzz-corpus: fuzz-build
	scripts/make-fuzz-corpus.sh $(FUZZ_BUILD)

# The daemon's tests under ThreadSanitizer (CI runs this after `make test-asan`): test_rspd,
# test_rspd_threads (planner, setpoint and snapshot threads on memq://; its table fixture is built
# by the TSan rsp-precompute, whose IK build is threaded too), test_rspd_exec and
# test_rspd_planproc (the planner process's records and restarts, with a fake rspd-plan). test/tsan.supp holds the
# suppressions, for third-party libraries only.
test-tsan: deps
	cmake -S . -B $(TSAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRSP_TSAN=ON $(CMAKE_ARGS)
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target test_rspd test_rspd_threads test_rspd_exec test_rspd_planproc rsp-precompute rspd-render
	cd $(TSAN_BUILD) && TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$(CURDIR)/test/tsan.supp" \
	  ctest --output-on-failure -R '^test_rspd(_threads|_exec|_planproc)?$$' --timeout 1800

bench: build
	@for b in $(BUILD)/bench/bench_*; do echo "== $$b"; $$b || exit 1; done
	@echo "== Fig. 12 sweep (rsp-figures compare: both gaits planned at each limit; CSV + PNG in $(BUILD)/bench-figures)"
	@$(BUILD)/tools/rsp-figures compare --tables $(TABLES_DIR) --out $(BUILD)/bench-figures
	@echo "== physics (scripts/bench-physics.sh: rsp-sim-robot --replay, MuJoCo at 1 kHz)"
	@scripts/bench-physics.sh $(BUILD) $(TABLES_DIR)
	@echo "== rspd (scripts/bench-daemon.sh: private network namespace, $(BENCH_DAEMON_SECONDS) s stream)"
	@scripts/bench-daemon.sh $(BUILD) $(TABLES_DIR) $(BENCH_DAEMON_SECONDS)
	@echo "== fuzz targets ($(BENCH_FUZZ_SECONDS) s each: executions and exec/s; make fuzz-long runs 10^7 each)"
	@$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=$(BENCH_FUZZ_SECONDS)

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
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) $(TSAN_BUILD)
