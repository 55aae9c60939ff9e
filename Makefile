# The two commands (README): `make demo` and `make test`. Each installs any
# missing Debian packages, configures and builds; then runs a real model or
# the whole test suite. A thin layer over CMake, as Neovim's Makefile is.
BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# compiled for this machine's CPU (CMake option SPROUT_NATIVE): these builds
# run where they are built; NATIVE=OFF gives a portable one
NATIVE ?= ON

.PHONY: all deps build demo test test-sanitize test-petsc test-petsc-sanitize bench install clean

all: build

deps:
	@bash .ci/deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPROUT_NATIVE=$(NATIVE)
	cmake --build $(BUILD) -j$(JOBS)

demo: build
	./$(BUILD)/sprout run models/fig06b_sphere_r2.lua -o out/fig06b --stats out/fig06b/stats.json
	./$(BUILD)/sprout render out/fig06b/fig06b_sphere_r2-000010.vtu --field residual_strain_rate --section y -o out/fig06b/fig06b.png
	@echo "look at out/fig06b/fig06b.png, or open out/fig06b/fig06b_sphere_r2.pvd in ParaView"

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# The suite under AddressSanitizer + UBSan, in its own build tree.
test-sanitize: deps
	cmake -S . -B $(BUILD)-asan -DCMAKE_BUILD_TYPE=Debug -DSPROUT_SANITIZE=ON
	cmake --build $(BUILD)-asan -j$(JOBS)
	cd $(BUILD)-asan && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j$(JOBS) -LE heavy

# The PETSc backend (solver=petsc, docs/scale.md) in its own build tree:
# installs petsc-dev and OpenMPI, builds with -DSPROUT_PETSC=ON and runs
# its MPI tests (ctest label petsc).
test-petsc:
	@bash .ci/deps.sh petsc
	cmake -S . -B $(BUILD)-petsc -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPROUT_NATIVE=$(NATIVE) -DSPROUT_PETSC=ON
	cmake --build $(BUILD)-petsc -j$(JOBS)
	cd $(BUILD)-petsc && ctest --output-on-failure -j$(JOBS) -R '^petsc_|api_misuse'

# The same MPI tests under AddressSanitizer + UBSan (leak reports off:
# OpenMPI's own allocations at exit would drown sprout's).
test-petsc-sanitize:
	@bash .ci/deps.sh petsc
	cmake -S . -B $(BUILD)-petsc-asan -DCMAKE_BUILD_TYPE=Debug -DSPROUT_SANITIZE=ON -DSPROUT_PETSC=ON
	cmake --build $(BUILD)-petsc-asan -j$(JOBS)
	cd $(BUILD)-petsc-asan && ASAN_OPTIONS=detect_leaks=0 ctest --output-on-failure -j$(JOBS) -R '^petsc_'

bench: build
	bash bench/run_step_bench.sh

# Install into PREFIX (default /usr/local): library, header, sprout.pc,
# CMake package, Lua module, CLI, docs and models. A portable build.
PREFIX ?= /usr/local
install: deps
	cmake -S . -B $(BUILD)-install -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPROUT_NATIVE=$(NATIVE) \
	      -DSPROUT_TESTS=OFF -DCMAKE_INSTALL_PREFIX=$(PREFIX)
	cmake --build $(BUILD)-install -j$(JOBS)
	cmake --install $(BUILD)-install

clean:
	rm -rf $(BUILD) $(BUILD)-asan $(BUILD)-install $(BUILD)-petsc $(BUILD)-petsc-asan
