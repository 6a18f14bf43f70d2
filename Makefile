# mptsc: entry points. `make demo` and `make test` do all set-up on a fresh machine.
SHELL := /bin/bash
.DEFAULT_GOAL := help

BUILD   ?= build
VENV    ?= .venv
PY      := $(VENV)/bin/python
STAMP   := $(BUILD)/.stamps

# Debian packages the host tests, the firmware targets (Cortex-M, RISC-V), the CMake
# package and the ECP rig need. Every program a test starts is listed in
# host_tests/harness/programs.py with its package, and host_tests/test_setup.py checks
# that the package is here.
APT_PACKAGES := gcc g++ clang make pkg-config coinor-libipopt-dev libeigen3-dev liblapack-dev \
                libblas-dev gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi \
                qemu-system-arm qemu-system-x86 busybox-static iproute2 libc6-dev valgrind \
                cppcheck git zstd python3-venv gcc-riscv64-unknown-elf picolibc-riscv64-unknown-elf \
                binutils-riscv64-unknown-elf qemu-system-misc cmake ninja-build

export PIP_CACHE_DIR := $(CURDIR)/$(BUILD)/cache/pip
export MPLBACKEND := Agg
# compiled host controllers (mptsc_gen.host) stay inside the project
export MPTSC_HOST_CACHE := $(CURDIR)/$(BUILD)/host

.PHONY: help setup demo test paper bench fuzz clean

help:
	@echo "make demo   - install what is missing, generate + run the Van der Pol closed loop"
	@echo "make test   - install what is missing, run every test (host_tests/)"
	@echo "make setup  - only the installation step"
	@echo "make paper  - reproduce the paper's Sec. III figures and Tables I/II: build/paper/report.md"
	@echo "make bench  - the timing table (fast subset of make paper) into BENCHMARKS.md"
	@echo "make fuzz   - a long fuzz campaign of mptsc-gen: make fuzz FUZZ_N=10000 FUZZ_SEED=7"

demo: setup
	@$(PY) host_tests/demo.py

# Two runs: the ECP 220 rig first and alone (its 100 Hz loop in a VM is real time, and
# measured: with both cores busy beside it 8 and 23 of its 1,200 periods were missed,
# against 0 to 3 on a quiet host), then every other test file on
# TEST_JOBS workers (pytest-xdist), each file in one worker so its module fixtures build
# once (the files that share the QEMU replays in one worker together: conftest.py). Both
# run; the exit status is non-zero if either failed.
# PYTEST_ARGS picks tests instead, in one run on one core:
#   make test PYTEST_ARGS="-k equivalence"
TEST_JOBS ?= 2
RIG_TESTS := host_tests/test_ecp220_rig.py
test: setup
ifeq ($(strip $(PYTEST_ARGS)),)
	@rc=0; \
	$(PY) -m pytest $(RIG_TESTS) || rc=$$?; \
	$(PY) -m pytest host_tests --ignore=$(RIG_TESTS) -n $(TEST_JOBS) --dist loadfile || rc=$$?; \
	exit $$rc
else
	@$(PY) -m pytest host_tests $(PYTEST_ARGS)
endif

# Figures, NRMSE sweep and timing tables of the paper, against Ipopt and SQP MPC (a few min).
paper: setup
	@PYTHONPATH=$(CURDIR)/host_tests $(PY) -m paper

# Rewrites its sections of BENCHMARKS.md only; BENCH picks sections: make bench BENCH=timing
bench: setup
	@PYTHONPATH=$(CURDIR)/host_tests $(PY) -m bench $(BENCH)

# Long fuzz campaign of mptsc-gen (host_tests/fuzz/README.md); the short one is in make test.
FUZZ_N    ?= 2000
FUZZ_SEED ?= 1
fuzz: setup
	@PYTHONPATH=$(CURDIR)/host_tests $(PY) -m fuzz --n $(FUZZ_N) --seed $(FUZZ_SEED) --out $(BUILD)/fuzz $(FUZZ_ARGS)

setup: $(STAMP)/apt $(STAMP)/venv

$(STAMP)/apt: Makefile
	@mkdir -p $(STAMP) $(BUILD)/cache/apt/partial
	@missing=$$(for p in $(APT_PACKAGES); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null \
	    | grep -q "install ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	    echo "setup: installing Debian packages:" $$missing; \
	    SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	    $$SUDO apt-get update -qq && \
	    DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends \
	        -o Dir::Cache::archives=$(CURDIR)/$(BUILD)/cache/apt $$missing >/dev/null || exit 1; \
	fi
	@touch $@

$(STAMP)/venv: pyproject.toml
	@mkdir -p $(STAMP)
	@test -x $(PY) || python3 -m venv $(VENV)
	@echo "setup: Python packages into $(VENV)"
	@$(PY) -m pip install -q --upgrade pip
	@$(PY) -m pip install -q -e '.[dev]'
	@touch $@

clean:
	rm -rf $(BUILD)
