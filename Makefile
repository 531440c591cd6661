# Thin wrapper over CMake. `make demo` and `make test` work on a fresh Debian machine.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

# The sanitizer build (ASan + UBSan, gcc) and the fuzz build (clang, libFuzzer) of `make test`.
SAN_BUILD ?= build-sanitize
FUZZ_BUILD ?= build-fuzz
FUZZ_CXX ?= clang++-14
FUZZ_SECONDS ?= 60
# Optimised enough to keep the suite quick under the sanitizers; asserts stay on. -g1 (line tables
# and function names, gcc's and clang's) is what the sanitizers' stack traces read: full debug
# information made these two trees' compiles 1.45x as long (the sanitized cmd_bench.cpp 32.5 s
# against 22.3 s).
CHECKED_FLAGS = -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DAER_BUILD_BENCH=OFF
# No leak checks here: Mesa's driver leaks, and eglTerminate unloads it before LeakSanitizer runs,
# so those leaks show as "<unknown module>" that no suppression can match. The fuzzers (no GL)
# check leaks.
SAN_ENV = ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1

.PHONY: all deps configure build demo test test-format test-unit test-sanitize test-fuzz bench clean

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

demo: deps
	@$(MAKE) --no-print-directory build
	@bash scripts/demo.sh $(BUILD)

# What CI runs (.ci/run): the build and its tests, the fuzzers for FUZZ_SECONDS each, then the whole
# suite again under AddressSanitizer and UndefinedBehaviorSanitizer; the output ends with that
# CTest summary.
test: deps
	@$(MAKE) --no-print-directory test-format
	@$(MAKE) --no-print-directory test-unit
	@$(MAKE) --no-print-directory test-fuzz
	@$(MAKE) --no-print-directory test-sanitize

# Every C++ source as .clang-format has it (clang-format-14 -i on the listed files mends them).
CLANG_FORMAT ?= clang-format-14
test-format:
	$(CLANG_FORMAT) --dry-run --Werror $$(git ls-files '*.cpp' '*.hpp' '*.h')

test-unit: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

$(SAN_BUILD)/CMakeCache.txt:
	cmake -S . -B $(SAN_BUILD) $(CHECKED_FLAGS) -DAER_SANITIZE=ON $(CMAKE_FLAGS)

test-sanitize: $(SAN_BUILD)/CMakeCache.txt
	cmake --build $(SAN_BUILD) -j $(JOBS)
	cd $(SAN_BUILD) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS)

# libFuzzer needs clang; fuzz/run.sh bakes its .aer seeds with the normal build's aer.
$(FUZZ_BUILD)/CMakeCache.txt:
	CXX=$(FUZZ_CXX) cmake -S . -B $(FUZZ_BUILD) $(CHECKED_FLAGS) -DAER_BUILD_FUZZERS=ON \
	  -DAER_BUILD_TESTS=OFF -DAER_BUILD_VIEWER=OFF $(CMAKE_FLAGS)

test-fuzz: build $(FUZZ_BUILD)/CMakeCache.txt
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target aer_fuzz_aer aer_fuzz_mesh
	bash fuzz/run.sh $(FUZZ_BUILD) $(BUILD)/aer $(FUZZ_SECONDS)

bench: deps
	@$(MAKE) --no-print-directory build
	$(BUILD)/bench/aer_bench_core
	$(BUILD)/bench/aer_bench_bake
	$(BUILD)/bench/aer_bench_render

clean:
	rm -rf $(BUILD) $(SAN_BUILD) $(FUZZ_BUILD) out
