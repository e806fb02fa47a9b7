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

format:
	cmake --build $(BUILD) --target format

clean:
	rm -rf $(BUILD) out
