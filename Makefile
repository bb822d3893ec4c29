# Entry points. Each target sets up (Debian packages, as root), configures
# and builds what it needs, so a fresh clone needs nothing else.
#   make demo           the study's static-drift chain on the bundled record
#   make test           every test (GoogleTest via ctest)
#   make test-sanitize  every test under AddressSanitizer + UBSan
#   make test-tsan      the engine, network and reliability tests under ThreadSanitizer
#   make bench          benchmarks + embedded-budget report
BUILD ?= build
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan
# What test-tsan builds: the framework and network tests and the plugins
# their graphs use (folder names under plugins/ and tests/).
TSAN_ONLY ?= ^(framework|network|reliability|checkpoint|null_sink|file_source|csv_sink|mems_sim_source)$$
JOBS ?= 2
CMAKE_FLAGS ?=

.PHONY: setup build demo test test-sanitize test-tsan bench install clean format

setup:
	@./scripts/setup.sh

$(BUILD)/build.ninja: | setup
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo $(CMAKE_FLAGS) >/dev/null

build: setup $(BUILD)/build.ninja
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@./scripts/demo.sh $(BUILD)

# After ctest, each test target lists the skipped tests with their reason
# (scripts/ctest_skipped.sh) and then exits with ctest's status.
test: build
	@cd $(BUILD) && status=0 && { ctest -j $(JOBS) --output-on-failure --timeout 600 || status=$$?; } && \
	  $(CURDIR)/scripts/ctest_skipped.sh . && exit $$status

test-sanitize: setup
	@cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DDRIFTFLOW_SANITIZE=ON \
	  -DDRIFTFLOW_BUILD_BENCH=OFF $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	@cd $(ASAN_BUILD) && status=0 && { ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest -j $(JOBS) --output-on-failure --timeout 900 || status=$$?; } && \
	  $(CURDIR)/scripts/ctest_skipped.sh . && exit $$status

# Debian's libzmq is not instrumented: tests/tsan_suppressions.txt says
# what that hides and why; the hand-over of message buffers is annotated
# (framework/src/runtime/tsan_handoff.hpp).
test-tsan: setup
	@cmake -S . -B $(TSAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDRIFTFLOW_TSAN=ON \
	  -DDRIFTFLOW_BUILD_BENCH=OFF -DDRIFTFLOW_ONLY='$(TSAN_ONLY)' $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(TSAN_BUILD) -j $(JOBS)
	@cd $(TSAN_BUILD) && status=0 && { \
	  TSAN_OPTIONS="halt_on_error=1:exitcode=66:second_deadlock_stack=1:suppressions=$(CURDIR)/tests/tsan_suppressions.txt" \
	  ctest -j $(JOBS) --output-on-failure --timeout 900 || status=$$?; } && \
	  $(CURDIR)/scripts/ctest_skipped.sh . && exit $$status

bench: build
	@./scripts/bench.sh $(BUILD)

install: build
	@cmake --install $(BUILD)

format:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	@rm -rf $(BUILD) $(ASAN_BUILD) $(TSAN_BUILD) out
