# Two entry points for a fresh Debian 12 machine: `make demo` and `make test`. Everything else is plain CMake.
BUILD ?= build
# libgomp spin-waits by default, which starves the other threads on a shared 2-core machine (see vit_model.h).
export OMP_WAIT_POLICY ?= PASSIVE
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
DEMO_OUT ?= reports/demo

.PHONY: deps configure build demo test bench asan tsan fuzz lint clean

deps:
	@./scripts/install-deps.sh

configure: deps
	@test -f $(BUILD)/build.ninja || cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# A short simulated servoing run on the built-in defaults (default poster, built-in backbone), then a report.
demo: build
	@./scripts/demo.sh $(BUILD) $(DEMO_OUT)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	@./scripts/run-benchmarks.sh $(BUILD)

# Unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (what CI runs besides `make test`); test suites
# named *Slow (long closed-loop runs) are left to the optimised build, and so are the integration tests of the
# packaging and the scripts (Install: a consumer built without the sanitizer runtime cannot link the instrumented
# libraries; Campaign: Slurm and shell around the same artvs sim the unit tests cover; Ros: node processes on
# Debian's uninstrumented ROS libraries, whose exit-time allocations LeakSanitizer would report; src/artvs/live,
# the loop those nodes wrap, runs here; the ROS 2 suites that start DDS participants, on Debian's uninstrumented
# Cyclone DDS and Fast DDS: their CDR parsing (Ros2Cdr) and the rosbag2 replay (Ros2Bag) run here, and the fuzz run
# covers both). -O1 -g1 (line tables, enough for the sanitizers' stack traces): GCC 12 compiles Eigen-heavy files
# under UBSan 2-2.5x slower at -O2 -g.
asan: deps
	@test -f build-asan/build.ninja || cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DARTVS_SANITIZE=ON -DARTVS_BUILD_BENCH=OFF
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j $(JOBS) -E "Slow\.|^Install\.|^Campaign\.|^Docs\.|^Ros\.|^Ros2(Node|Args|MoveitServo|FastDds|Security)\."

# Data races in the threaded live loop (LiveLoop::MultiRate: the method on a worker thread) and the node logic
# around it, under ThreadSanitizer. Not in CI (a third full build of the library); run it after changing either.
tsan: deps
	@test -f build-tsan/build.ninja || cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS=-fsanitize=thread \
	  -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread -DARTVS_BUILD_BENCH=OFF
	@cmake --build build-tsan -j $(JOBS) --target test_live test_node
	@build-tsan/tests/test_live --gtest_filter='LiveMultiRate*:LiveServo*' && build-tsan/tests/test_node --gtest_filter='ServoCore*'

# Layout (.clang-format) and static analysis (cppcheck) of the library and the CLI; CI runs it first. Findings are
# fixed, or suppressed inline with the reason beside them.
lint: deps
	@git ls-files '*.cpp' '*.h' | xargs clang-format --dry-run --Werror
	@cppcheck --quiet --error-exitcode=1 --inline-suppr --enable=warning,performance,portability --std=c++20 \
	  --language=c++ -I src --suppress=missingIncludeSystem src apps ros/src ros2/src

fuzz: deps
	@./scripts/run-fuzz.sh

clean:
	rm -rf $(BUILD) build-asan build-tsan build-fuzz
