# The two commands of the README: `make run` and `make test`. Both install what is missing first.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

# Sanitizer and fuzzing jobs (docs/reliability.md): -O1 with assertions, no benchmarks.
SAN_FLAGS = -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DCMAKE_C_FLAGS_DEBUG=-O1 -DRIPPLES_BENCHMARKS=OFF -DRIPPLES_MPI=OFF
# ASan+UBSan with g++: the same compiler as the Release tree, so the tests see the same numbers
# (clang pours different beds: docs/reliability.md). TSan and libFuzzer need clang.
ASAN_CC ?= gcc
ASAN_CXX ?= g++
CLANG_CC ?= clang-14
CLANG_CXX ?= clang++-14
SAN_ENV = ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=1 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_SYMBOLIZER_PATH=/usr/bin/llvm-symbolizer-14
# Left out of the ASan run: WindTransport.* (about 3 min in Release and 6 under ASan on 2 cores,
# the whole coupled run; every law and step they use is covered by the other tests).
ASAN_EXCLUDE ?= ^WindTransport\.
# Of the command-line tests, the error paths (seconds each); the others are whole runs.
ASAN_CLI ?= ^cli\.bad_
# TSan: LLVM's libomp loads Archer, which tells TSan about OpenMP's barriers; libomp's own
# uninstrumented internals are ignored. (g++ with libgomp: false races on every barrier.)
TSAN_ENV = TSAN_OPTIONS=halt_on_error=1:ignore_noninstrumented_modules=1
# The tests that run the threaded loops: contacts, fluid forces and whole steps; the first half
# step; the neighbour build.
TSAN_TESTS ?= test_threaded_contacts test_integrator test_neighbor_list
FUZZ_TARGETS ?= $(patsubst fuzz/fuzz_%.cpp,%,$(wildcard fuzz/fuzz_*.cpp))
FUZZ_SECONDS ?= 600

.PHONY: soak figures deps build run test test-release test-asan test-tsan test-fuzz fuzz-build fuzz bench bench-bed45k bench-micro bench-paper validate format clean

deps:
	@bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)

# The built-in default case; results in out/.
run: build
	./$(BUILD)/src/ripples run --output out

# Every job runs even when an earlier one fails; the summary lists each job's time and result.
test: deps
	@status=0; summary=""; \
	for job in test-release test-asan test-tsan test-fuzz; do \
	  start=$$(date +%s); \
	  if $(MAKE) --no-print-directory $$job; then r=passed; else r=FAILED; status=1; fi; \
	  summary="$$summary\n  $$job: $$r in $$(( $$(date +%s) - start )) s"; \
	done; \
	printf "make test:$$summary\n"; exit $$status

test-release: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900

test-asan: deps
	CC=$(ASAN_CC) CXX=$(ASAN_CXX) cmake -S . -B build-asan $(SAN_FLAGS) -DRIPPLES_SANITIZE=address,undefined
	cmake --build build-asan -j $(JOBS)
	cd build-asan && export $(SAN_ENV) && \
	  ctest --output-on-failure -j $(JOBS) --timeout 900 -L 'unit|verification|config|io' -E '$(ASAN_EXCLUDE)'; \
	  a=$$?; ctest --output-on-failure -j $(JOBS) --timeout 900 -R '$(ASAN_CLI)' && [ $$a -eq 0 ]

test-tsan: deps
	CC=$(CLANG_CC) CXX=$(CLANG_CXX) cmake -S . -B build-tsan $(SAN_FLAGS) -DRIPPLES_SANITIZE=thread
	cmake --build build-tsan -j $(JOBS) --target $(TSAN_TESTS)
	for n in 2 3; do for t in $(TSAN_TESTS); do OMP_NUM_THREADS=$$n $(TSAN_ENV) ./build-tsan/tests/$$t || exit 1; done; done

fuzz-build: deps
	CC=$(CLANG_CC) CXX=$(CLANG_CXX) cmake -S . -B build-fuzz $(SAN_FLAGS) -DRIPPLES_TESTS=OFF \
	  -DRIPPLES_SANITIZE=address,undefined -DRIPPLES_FUZZ=ON
	cmake --build build-fuzz -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))

# The short fuzz runs of the test suite (RIPPLES_FUZZ_SECONDS each, fuzz/CMakeLists.txt): every
# target (config, bed, checkpoint; behind the seal bed_edit, checkpoint_edit, runfile_edit), JOBS
# at once (each fuzzer is one process with its own corpus and input file). FUZZ_EXCLUDE (a ctest
# regex, empty by default) leaves some out.
FUZZ_EXCLUDE ?=
test-fuzz: fuzz-build
	cd build-fuzz && ctest --output-on-failure -j $(JOBS) --timeout 900 -L fuzz $(if $(FUZZ_EXCLUDE),-E '$(FUZZ_EXCLUDE)')

# Longer fuzzing: make fuzz [FUZZ_TARGETS=bed] [FUZZ_SECONDS=3600]; findings in build-fuzz/fuzz-work/.
fuzz: fuzz-build
	@status=0; for t in $(FUZZ_TARGETS); do \
	  bash fuzz/run.sh build-fuzz/fuzz/fuzz_$$t $$t $(FUZZ_SECONDS) build-fuzz/fuzz-work || status=1; \
	done; exit $$status

# Transport figures (Figs. S3a, S4, S5a) of the default case's run in out/ (after make run), in
# out/figures/; a threshold or sweep folder: python3 scripts/plot_transport.py sweep DIR (docs/transport.md).
figures:
	/usr/bin/python3 scripts/plot_transport.py run out

# Soak test of checkpoint/restart: the default case ~1 h, interrupted and resumed (docs/restart.md).
soak: build
	bash scripts/soak.sh $(BUILD)

# The performance report (docs/performance.md): bed45k side by side with LAMMPS, cost against N,
# the coupled step at u*/u_th = 3, microbenchmarks; 10-15 minutes, on a quiet machine.
bench: build
	@bash scripts/install-deps.sh bench
	bash bench/run_performance.sh $(BUILD)

# The paper's case in steady transport, quiescent bed off and on (bench/paper_case.sh; 10 minutes,
# plus 10 the first time to make its transport state).
bench-paper: build
	bash bench/paper_case.sh $(BUILD)/src/ripples

# bed45k with LAMMPS alone (5 minutes).
bench-bed45k: build
	@bash scripts/install-deps.sh bench
	bash bench/run_bed45k.sh $(BUILD)

# The Google Benchmark microbenchmarks alone.
bench-micro: build
	./$(BUILD)/bench/bench_micro

# Opt-in validation runs (minutes; not part of make test). Today: the check that the coupling numerics
# are converged (~8 min, docs/coupling_convergence.md) and the ParaView check if pvpython is installed.
validate: build
	./$(BUILD)/tests/test_wind_transport --gtest_also_run_disabled_tests --gtest_filter='*DISABLED*'
	@if command -v pvpython >/dev/null; then ./$(BUILD)/src/ripples run --output out-validate --duration 2 \
	  && pvpython --force-offscreen-rendering scripts/check_paraview.py out-validate/run.xdmf; \
	  else echo "pvpython not found: skipping the ParaView check (apt-get install paraview python3-paraview)"; fi

format:
	cmake --build $(BUILD) --target format

clean:
	rm -rf $(BUILD) build-asan build-tsan build-fuzz out
