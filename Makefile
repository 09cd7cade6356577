# trackdem build. `make` builds ./trackdem; `make test` runs the cmocka suite (and installs the
# Debian packages first when they are missing); `make asan` runs the same suite under ASan+UBSan;
# `make demo` runs cases/weeder_exciter_g5.json end to end (scripts/demo.sh); `make bench` runs the
# benchmarks; `make deps` installs packages.
#
# Sources are picked up by wildcard, so a new module is a new file and no Makefile edit, and a new
# subsystem folder under src/ is picked up the same way (docs/DEVELOPING.md, "The house"):
#   src/*/*.c src/*/*/*.c kernels/*.c  -> libtrackdem.a (+ src/*/*.cpp: src/mb/fcl_bridge.cpp)
#   src/cli/main.c                     -> trackdem
#   bench/*.c                          -> linked into trackdem and the tests, not into the library
#                                         (the scenes `trackdem bench` and small-N tests share)
#   tests/test_<name>.c                -> one cmocka binary per module
# Includes name a header by its path under src/ ("mb/world.h") unless it sits in the same folder,
# and kernels/ headers by their name.

# The outer make checks the Debian packages first, then runs the real build in an inner make, so
# that pkg-config and mpicc are asked only once the packages are there (a fresh machine has none).
ifeq ($(TD_INNER),)
.PHONY: all test asan demo bench clean deps fuzz fuzz-smoke
all test asan demo bench:
	@sh scripts/deps.sh
	@$(MAKE) --no-print-directory TD_INNER=1 $@
deps:
	@sh scripts/deps.sh fuzz && echo "trackdem: all Debian packages present (with clang for make fuzz)"
# libFuzzer harnesses (tests/fuzz/, docs/fuzzing.md): built with clang under ASan + UBSan into
# build-fuzz/; `make fuzz` runs each for FUZZ_SECONDS (default 60), `make fuzz-smoke` a fixed
# 20000 inputs each (seed 1) plus the saved regressions (what CI runs).
fuzz fuzz-smoke:
	@sh scripts/deps.sh fuzz
	@$(MAKE) --no-print-directory TD_INNER=1 BUILD=build-fuzz SAN=fuzz CC=clang CXX=clang++ DEM_ARCH= fuzz-build
	@sh scripts/fuzz.sh build-fuzz $(if $(filter fuzz-smoke,$@),smoke,$${FUZZ_SECONDS:-60})
clean:
	rm -rf build build-asan build-fuzz build-memcheck trackdem
else

BUILD    ?= build
SAN      ?= 0
CC       ?= gcc
CXX      ?= g++
# -O3 (unrolling, inlining, more vectorisation) changes no result: no fast-math, ISO C mode
# contracts no multiply-add, and the generic x86-64 ISA has no fused multiply-add to contract
# into (the native ISA is for the objects named under DEM_ARCH below, checked for it). Measured
# against -O2 on the harvester: the same bytes, 1.3x less time (docs/integrator.md).
OPT      ?= -O3
PKGS     := fcl ccd libcjson cmocka gsl

WARN     := -Wall -Wextra -Werror
CFLAGS_  := -std=c11 $(OPT) -g $(WARN) -fopenmp -D_DEFAULT_SOURCE -MMD -MP
# The kernel boundary (docs/DEVELOPING.md, STYLE 1): kernels/ sees only kernels/ and the C library
# (-Ikernels, no package or MPI flags) and holds no threading: its rule refuses `omp parallel`,
# omp_* calls and __atomic builtins (the threads and the work stealing are src/dem/dem_parallel.c's).
# Everything else sees src/ and kernels/.
SRC_INC  := -Isrc -Ikernels
KERN_INC := -Ikernels
KERN_THREADING := pragma omp (parallel|for|barrier|critical|atomic|single|master|task)|omp_[a-z_]+\(|__atomic_|<omp\.h>
CXXFLAGS_:= -std=c++17 $(OPT) -g $(WARN) -fopenmp -Isrc -Ikernels -MMD -MP
# SuiteSparse KLU (the implicit integrator's sparse LU, src/mb/linsolve.c): Debian's 5.12 ships no
# pkg-config file, so its include directory and libraries are named here.
KLU_LIBS := -lklu -lamd -lcolamd -lbtf -lsuitesparseconfig
LDLIBS_   = $(shell pkg-config --libs $(PKGS) 2>/dev/null || echo -lfcl -lccd -lcjson -lcmocka -lgsl -lgslcblas) $(KLU_LIBS) -lstdc++ -lm
PKGCFLAGS = $(shell pkg-config --cflags $(PKGS) 2>/dev/null | sed 's/-std=c++11//') -I/usr/include/suitesparse

# MPI (sweeps): used when mpicc is there; a binary built without it runs sweeps serially.
MPI_CFLAGS := $(shell mpicc --showme:compile 2>/dev/null)
MPI_LIBS   := $(shell mpicc --showme:link 2>/dev/null)
ifneq ($(strip $(MPI_CFLAGS)),)
  SRC_INC += -DTD_HAVE_MPI $(MPI_CFLAGS)
  LDLIBS_ += $(MPI_LIBS)
endif

ifeq ($(SAN),1)
  SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -DTD_DEBUG
  CFLAGS_  += $(SANFLAGS)
  CXXFLAGS_+= $(SANFLAGS)
  LDFLAGS_ += $(SANFLAGS)
endif
# The fuzz build (clang): every object instrumented for libFuzzer's coverage, the harnesses linked
# with its driver (tests/fuzz/fuzz_<reader>.c -> build-fuzz/fuzz/fuzz_<reader>).
ifeq ($(SAN),fuzz)
  SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -DTD_DEBUG
  CFLAGS_  += $(SANFLAGS) -fsanitize=fuzzer-no-link -Wno-pass-failed  # instrumented loops do not vectorise
  CXXFLAGS_+= $(SANFLAGS) -fsanitize=fuzzer-no-link
  LDFLAGS_ += $(SANFLAGS)
endif
FUZZ_SRC := $(wildcard tests/fuzz/fuzz_*.c)
FUZZ_BIN := $(FUZZ_SRC:tests/fuzz/%.c=$(BUILD)/fuzz/%)
# The DEM kernels (kernels/dem_pair.c, see there; the plane-wall scan and the block move of dem_wall.c
# and dem_integrate.c; the body walls' box scan of dem_body_wall.c; and the fused step's chunk loop in src/dem/dem_parallel.c, which inlines the
# kernels' per-particle moves) are written for the vectoriser: sqrt
# without errno and divisions that may be computed in every lane (no FP traps): neither changes a
# result, only errno and exception flags. Plus the build machine's vector ISA
# (AVX-512 on this project's machines; CI builds on the machine it runs on). `make DEM_ARCH=` builds
# it for plain x86-64: the same bits, as ISO C mode contracts no multiply-add. -O3 (unrolling, more
# vectorisation) changes no result either: no fast-math.
DEM_ARCH ?= -march=native
$(BUILD)/kernels/dem_pair.o: CFLAGS_ += -O3 -fno-math-errno -fno-trapping-math $(DEM_ARCH)
# The cylinder-box manifold (kernels/manifold_cylinder_box.c: rollers, sprockets and the exciter on
# track shoes, a third of a vehicle step) batches its candidate normals and runs its three
# great-circle searches side by side for the same vectoriser, under the same rule: the same bits.
$(BUILD)/kernels/manifold_cylinder_box.o: CFLAGS_ += -O3 -fno-math-errno -fno-trapping-math $(DEM_ARCH)
# The bushing lanes (kernels/bushing_batch.c: a track's bushings 8 at a time, a seventh of a
# vehicle step one by one), likewise: each lane is the scalar element's arithmetic.
$(BUILD)/kernels/bushing_batch.o: CFLAGS_ += -O3 -fno-math-errno -fno-trapping-math $(DEM_ARCH)
# The native objects are checked after compiling for fused multiply-adds, which would change the
# bits against the portable build: GCC 12's vectoriser fuses a*b -+ c lane pairs into vfmaddsub
# even under -ffp-contract=off (seen in src/mb/collide.c at -O3 -march=native), so the rule for
# these objects is a check, not a flag.
NATIVE_OBJ := $(addprefix $(BUILD)/,kernels/dem_pair.o kernels/dem_wall.o kernels/dem_body_wall.o kernels/dem_integrate.o \
                kernels/manifold_cylinder_box.o kernels/bushing_batch.o src/dem/dem_parallel.o)
no_fma = $(if $(filter $(1),$(NATIVE_OBJ)),@! objdump -d $(1) | grep -qE '[[:space:]]vfn?m(add|sub)' || \
  { echo "$(1): fused multiply-add in a native object (not the portable build's bits); see the Makefile"; rm -f $(1); exit 1; })
$(BUILD)/kernels/dem_wall.o $(BUILD)/kernels/dem_body_wall.o $(BUILD)/kernels/dem_integrate.o $(BUILD)/src/dem/dem_parallel.o: CFLAGS_ += -O3 $(DEM_ARCH)
CFLAGS_   += $(CFLAGS)
CXXFLAGS_ += $(CXXFLAGS)
LDFLAGS_  += -fopenmp $(LDFLAGS)

LIB_C    := $(filter-out src/cli/main.c,$(wildcard src/*.c src/*/*.c src/*/*/*.c kernels/*.c))
LIB_CXX  := $(wildcard src/*.cpp src/*/*.cpp src/*/*/*.cpp)
LIB_OBJ  := $(LIB_C:%.c=$(BUILD)/%.o) $(LIB_CXX:%.cpp=$(BUILD)/%.o)
BENCH_OBJ:= $(patsubst %.c,$(BUILD)/%.o,$(wildcard bench/*.c))
TEST_SRC := $(wildcard tests/test_*.c)
TEST_BIN := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)

# Checkpoints are read back only by the build that wrote them (docs/checkpoints.md): the build id is
# the compiler, the flags that change code, and a checksum of every source of the library. The
# checkpoint module is rebuilt whenever another object is, so the id it carries is current.
TD_BUILD_ID := $(shell { $(CC) --version 2>/dev/null | sed -n 1p; echo "$(OPT) $(SAN) $(DEM_ARCH)"; \
                 cat $(sort $(LIB_C) $(LIB_CXX) $(wildcard src/*/*.h kernels/*.h)); } | cksum | tr ' ' '-')
$(BUILD)/src/io/checkpoint.o: CFLAGS_ += -DTD_BUILD_ID='"$(TD_BUILD_ID)"'
$(BUILD)/src/io/checkpoint.o: $(filter-out $(BUILD)/src/io/checkpoint.o,$(LIB_OBJ))

ifeq ($(BUILD),build)
  TRACKDEM := trackdem
else
  TRACKDEM := $(BUILD)/trackdem
endif

.PHONY: all test asan demo bench
all: $(TRACKDEM)

$(BUILD)/kernels/%.o: kernels/%.c
	@mkdir -p $(dir $@)
	@! grep -nE '$(KERN_THREADING)' $< $(wildcard kernels/*.h) || \
	  { echo "kernels/: threading found above; it belongs in src/ (src/dem/dem_parallel.c)"; exit 1; }
	$(CC) $(CFLAGS_) $(KERN_INC) -c $< -o $@
	$(call no_fma,$@)
$(BUILD)/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_) $(SRC_INC) $(PKGCFLAGS) -c $< -o $@
	$(call no_fma,$@)
$(BUILD)/%.o: %.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS_) $(PKGCFLAGS) -c $< -o $@

$(BUILD)/libtrackdem.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(TRACKDEM): $(BUILD)/src/cli/main.o $(BENCH_OBJ) $(BUILD)/libtrackdem.a
	$(CXX) $(LDFLAGS_) -o $@ $^ $(LDLIBS_)

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(BENCH_OBJ) $(BUILD)/libtrackdem.a
	$(CXX) $(LDFLAGS_) -o $@ $^ $(LDLIBS_)

$(BUILD)/fuzz/%: $(BUILD)/tests/fuzz/%.o $(BUILD)/libtrackdem.a
	@mkdir -p $(dir $@)
	$(CXX) $(LDFLAGS_) -fsanitize=fuzzer -o $@ $^ $(LDLIBS_)

.PHONY: fuzz-build
fuzz-build: $(FUZZ_BIN)

# The suite: every tests/test_*.c binary, then one closing line "N passed, N failed".
test: $(TRACKDEM) $(TEST_BIN)
	@sh scripts/run_tests.sh $(TRACKDEM) $(TEST_BIN)

asan:
	@$(MAKE) --no-print-directory TD_INNER=1 BUILD=build-asan SAN=1 OPT=-O1 test

demo: $(TRACKDEM)
	@sh scripts/demo.sh ./$(TRACKDEM)

bench: $(TRACKDEM)
	@sh scripts/bench.sh ./$(TRACKDEM)

.SECONDARY:
-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
endif
