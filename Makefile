# Thin driver over CMake (as KISS-ICP does). `make demo` and `make test` do all the set-up themselves.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_ARGS ?=
DEMO_DIR ?= $(BUILD_DIR)/demo
SANITIZE_DIR ?= build-sanitize
FUZZ_DIR ?= $(BUILD_DIR)/fuzz
FUZZ_CPU_SECONDS ?= 60

.PHONY: all deps configure build test test-sanitize fuzz demo docs-images bench format format-check clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_ARGS)

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && env -u DISPLAY ctest --output-on-failure -j $(JOBS) --timeout 900

# The whole test suite again under AddressSanitizer + UndefinedBehaviorSanitizer, in its own build directory.
test-sanitize: deps
	@cmake -S . -B $(SANITIZE_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Sanitize $(CMAKE_ARGS)
	@cmake --build $(SANITIZE_DIR) -j $(JOBS)
	@cd $(SANITIZE_DIR) && env -u DISPLAY ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/lsan-suppressions.txt:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS) --timeout 3600 -LE fuzz

# Every fuzz target for FUZZ_CPU_SECONDS of CPU each, one after the other (docs/reliability.md).
fuzz: deps
	@python3 scripts/fuzz.py build $(FUZZ_DIR) --jobs $(JOBS)
	@python3 scripts/fuzz.py campaign $(FUZZ_DIR) --cpu-seconds $(FUZZ_CPU_SECONDS)

demo: build
	@env -u DISPLAY bash scripts/demo.sh $(BUILD_DIR) $(DEMO_DIR)

# The figures README.md and docs/ show, copied from the demo's output (docs/images/SOURCES.txt).
docs-images: demo
	@bash scripts/docs-images.sh $(DEMO_DIR)

bench: build
	@bash scripts/bench.sh $(BUILD_DIR)

format:
	@find src maps render tools tests examples benchmarks fuzz \( -name '*.cpp' -o -name '*.hpp' \) | xargs clang-format -i

format-check: deps
	@find src maps render tools tests examples benchmarks fuzz \( -name '*.cpp' -o -name '*.hpp' \) | xargs clang-format --dry-run --Werror

clean:
	@rm -rf $(BUILD_DIR)
