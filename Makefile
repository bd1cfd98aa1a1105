# Thin driver over CMake (as KISS-ICP does). `make demo` and `make test` do all the set-up themselves.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_ARGS ?=
DEMO_DIR ?= $(BUILD_DIR)/demo

.PHONY: all deps configure build test demo bench format format-check clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_ARGS)

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && env -u DISPLAY ctest --output-on-failure -j $(JOBS) --timeout 900

demo: build
	@env -u DISPLAY bash scripts/demo.sh $(BUILD_DIR) $(DEMO_DIR)

bench: build
	@bash scripts/bench.sh $(BUILD_DIR)

format:
	@find src maps render tools tests examples benchmarks \( -name '*.cpp' -o -name '*.hpp' \) | xargs clang-format -i

format-check: deps
	@find src maps render tools tests examples benchmarks \( -name '*.cpp' -o -name '*.hpp' \) | xargs clang-format --dry-run --Werror

clean:
	@rm -rf $(BUILD_DIR)
