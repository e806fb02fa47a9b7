# The two commands of the README: `make run` and `make test`. Both install what is missing first.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps build run test bench validate format clean

deps:
	@bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)

# The built-in default case; results in out/.
run: build
	./$(BUILD)/src/ripples run --output out

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900

# bed45k side by side with LAMMPS (minutes; see docs/performance.md).
bench: build
	@bash scripts/install-deps.sh bench
	bash bench/run_bed45k.sh $(BUILD)

# Opt-in validation runs (minutes; not part of make test). Today: the coupling-numerics check of
# issue 3, which is known to fail (docs/wind.md), and the ParaView check if pvpython is installed.
validate: build
	./$(BUILD)/tests/test_wind_transport --gtest_also_run_disabled_tests --gtest_filter='*DISABLED*'
	@if command -v pvpython >/dev/null; then ./$(BUILD)/src/ripples run --output out-validate --duration 2 \
	  && pvpython --force-offscreen-rendering scripts/check_paraview.py out-validate/run.xdmf; \
	  else echo "pvpython not found: skipping the ParaView check (apt-get install paraview python3-paraview)"; fi

format:
	cmake --build $(BUILD) --target format

clean:
	rm -rf $(BUILD) out
