# stereorig: `make demo` and `make test` each set everything up from a fresh clone (Debian 12, root).
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
BUILD := build/wheel
JOBS ?= 2
export CMAKE_BUILD_PARALLEL_LEVEL := $(JOBS)
export CCACHE_DIR ?= $(CURDIR)/build/ccache
# Paths under the checkout hashed relative to the build dir: the standalone build of `make test-examples`
# (build/standalone) then reuses the wheel build's objects (build/wheel) instead of compiling the library again.
export CCACHE_BASEDIR ?= $(CURDIR)

.PHONY: deps deps-core venv venv-core lint format build build-core build-bench test test-cpp test-python \
  test-examples test-stubs build-asan test-asan test-hardware test-v4l2 test-ros test-v4l2-and-ros \
  run-v4l2 run-ros run-asan run-cpp run-python run-examples run-stubs run-v4l2-and-ros release-suites \
  suites-beside-asan-build fuzz demo bench clean

# Debian packages: `deps-core` is what the library and the demo need, `deps` adds what the test suites use
# (GoogleTest, qemu for the V4L2 VM, ROS 1). scripts/install-deps.sh lists both sets.
deps:
	./scripts/install-deps.sh all

deps-core:
	./scripts/install-deps.sh core

# The venv carries the build tools too, so the wheel builds without isolation into a persistent,
# incremental build dir ($(BUILD)): editing one .cpp rebuilds in seconds.
$(VENV)/.stamp: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q "scikit-build-core>=0.10" "pybind11>=2.12" "cmake>=3.18" ninja numpy \
	  pytest pytest-xdist hypothesis pyyaml mypy pybind11-stubgen matplotlib "ruff==0.17.8" "clang-format==23.1.5"
	touch $@

venv: deps $(VENV)/.stamp

venv-core: deps-core $(VENV)/.stamp

# Every option is passed on every build, so switching between these targets reconfigures the one build dir
# (objects are kept) instead of carrying an old choice in the CMake cache.
PIP_BUILD = $(VPY) -m pip install -q --no-build-isolation --no-deps -C build-dir=$(BUILD)

# The library, the bindings and the C++ unit tests (no benchmarks: `make bench` builds those).
build: venv
	$(PIP_BUILD) -C cmake.define.STEREORIG_BUILD_TESTS=ON -C cmake.define.STEREORIG_BUILD_BENCHMARKS=OFF .

# The library and the bindings only: what `make demo` needs.
build-core: venv-core
	$(PIP_BUILD) -C cmake.define.STEREORIG_BUILD_TESTS=OFF -C cmake.define.STEREORIG_BUILD_BENCHMARKS=OFF .

build-bench: venv
	$(PIP_BUILD) -C cmake.define.STEREORIG_BUILD_TESTS=ON -C cmake.define.STEREORIG_BUILD_BENCHMARKS=ON .

# Style first: a slip fails in seconds, before anything compiles. `make format` applies the same rules.
CXX_SOURCES = $(shell find cpp bindings examples -name '*.cpp' -o -name '*.h')
PY_PATHS := python tests benchmarks scripts examples
lint: venv
	@echo "lint: clang-format --dry-run -Werror over cpp/ bindings/ examples/; ruff check + format --check over $(PY_PATHS)"
	@$(VENV)/bin/clang-format --dry-run -Werror $(CXX_SOURCES)
	@$(VENV)/bin/ruff check -q $(PY_PATHS)
	@$(VENV)/bin/ruff format -q --check $(PY_PATHS)
	@echo "lint: clean"

format: venv
	$(VENV)/bin/clang-format -i $(CXX_SOURCES)
	$(VENV)/bin/ruff check -q --fix $(PY_PATHS)
	$(VENV)/bin/ruff format -q $(PY_PATHS)

# After the build, the release suites (ctest, pytest, the C++ examples, the stubs) run one after the other while
# the sanitizer build compiles beside them: pytest keeps about 1.4 of the 2 cores busy and ctest ends in a tail, and
# the compiler takes what they leave. Each branch's output is printed whole when it ends (--output-sync). The
# run-* targets are the suites' recipes without the build prerequisite, which a sub-make would otherwise remake.
# The V4L2 VM streams at the camera's rate and counts dropped frames: it runs beside the ROS suite only, never
# beside the sanitizer ctest (measured: with the three together the VM drops frames and its tests fail).
test: lint build
	@$(MAKE) --no-print-directory suites-beside-asan-build
	@$(MAKE) --no-print-directory run-asan
	@$(MAKE) --no-print-directory run-v4l2-and-ros
	@echo "make test: all suites passed"

suites-beside-asan-build:
	@$(MAKE) --no-print-directory -j2 --output-sync=recurse release-suites build-asan

release-suites:
	@$(MAKE) --no-print-directory -j1 run-cpp run-python run-examples run-stubs

test-cpp: build
	@$(MAKE) --no-print-directory run-cpp

run-cpp:
	$(VENV)/bin/ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# Two workers (pytest-xdist): the suite keeps about 1.4 of the 2 cores busy when run alone. loadgroup: the cases
# of one hostile-input table (tests/hostile, xdist_group) go to one worker, which runs the table's child once.
test-python: build
	@$(MAKE) --no-print-directory run-python

run-python:
	cd tests && ../$(VPY) -m pytest -q -n $(JOBS) --dist loadgroup

# A C++ app built against the installed package (find_package(stereorig CONFIG)), then run.
test-examples: build
	@$(MAKE) --no-print-directory run-examples

run-examples:
	$(VPY) scripts/build_cpp_example.py

# V4L2 against a real kernel driver: Debian's kernel with vivid under qemu (TCG), the host root shared
# read-only; runs tests/v4l2_vm_smoke.py and tests/test_v4l2.py inside with the installed package.
# Kernel and initramfs are cached in build/v4l2-vm/. See scripts/v4l2_vm/README.md.
test-v4l2: build
	@$(MAKE) --no-print-directory run-v4l2

# ROS 1 integration (stereorig.ros) against Debian 12's ROS: a private rosmaster on a free loopback port,
# our undistort node next to Debian's image_proc. Debian's ROS Python (/usr/lib/python3/dist-packages) goes
# after the venv's site-packages (tests/ros/conftest.py), so the venv's NumPy 2 wins over Debian's.
test-ros: build
	@$(MAKE) --no-print-directory run-ros

# The VM keeps one core busy (qemu, one TCG thread) and the ROS suite a little more than one: side by side they
# take the VM's time instead of the sum (measured: 77 s and 49 s alone). Each suite's output is printed whole
# when it ends (--output-sync); either failing fails the target.
test-v4l2-and-ros: build
	@$(MAKE) --no-print-directory run-v4l2-and-ros

run-v4l2-and-ros:
	@$(MAKE) --no-print-directory -j2 --output-sync=target run-v4l2 run-ros

# The suites' recipes without the build prerequisite (the test-* targets above build first).
run-v4l2:
	scripts/v4l2_vm/run --python $(VPY)

run-ros:
	$(VPY) -m pytest -q tests/ros

# Real cameras (Xtion / PrimeSense / Kinect v1) plugged into this machine; fails when none is present.
test-hardware: build
	cd tests && ../$(VPY) -m pytest -q hardware

test-stubs: build
	@$(MAKE) --no-print-directory run-stubs

run-stubs:
	$(VPY) scripts/check_stubs.py

# The parsers of outside files under a long hypothesis run (make test runs 150 cases per parser of the same
# tests/fuzz/; this draws new random ones each time). FUZZ_EXAMPLES=N sets the cases per parser.
FUZZ_EXAMPLES ?= 20000
fuzz: build
	cd tests && STEREORIG_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) STEREORIG_FUZZ_RANDOM=1 ../$(VPY) -m pytest -q -n $(JOBS) fuzz

# AddressSanitizer + UBSan on the C++ unit tests (separate build dir). -O1 -g1 (line tables only): reports keep
# file:line, and the build takes about half the time of -O2 -g (measured on calibrate.cpp: 175 s vs 312 s).
# The SIMD kernels are compiled for the Highway targets this CPU runs plus the portable one
# (STEREORIG_SIMD_TARGETS=native; the wheel keeps every target).
build-asan: deps venv
	$(VENV)/bin/cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DSTEREORIG_SIMD_TARGETS=native \
	  -DSTEREORIG_SANITIZE=ON -DSTEREORIG_BUILD_PYTHON=OFF -DSTEREORIG_BUILD_TESTS=ON -DSTEREORIG_BUILD_BENCHMARKS=OFF \
	  -DCMAKE_MAKE_PROGRAM=$(CURDIR)/$(VENV)/bin/ninja
	$(VENV)/bin/cmake --build build/asan -j $(JOBS)

test-asan: build-asan
	@$(MAKE) --no-print-directory run-asan

run-asan:
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  $(VENV)/bin/ctest --test-dir build/asan --output-on-failure -j $(JOBS)

demo: build-core
	$(VPY) -m stereorig.demo --out out/demo

bench: build-bench
	@for b in benchmarks/[!_]*.py; do echo "== $$b"; $(VPY) $$b || exit 1; done

clean:
	rm -rf build $(VENV) out
