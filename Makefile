# rt — build, run, test, benchmark. GNU Make; no other build system.
#
#   make run     install missing Debian packages, build, prepare meshes/, start the
#                viewer on the default scene (or render it headless to out.png
#                without a display)
#   make test    install, build, run every test, then again under ASan+UBSan
#   make         build only (installs nothing): build/rt, and build/rtview and
#                build/rt-mpi where GLFW and OpenMPI build (probed, see below)
#   make bench   benchmarks (bench/README.md)    make fuzz   the scene-loader fuzzer
#
# Layout: src/core (grouped: film, geometry, transport, io; internal headers in
# src/core/internal) → build/librt.a (no GL), src/cli → build/rt,
# src/viewer → build/rtview. Files in src/viewer named gl_*.c hold the GL code
# (linked with libGL in the viewer, with OSMesa in tests/display); main.c holds
# the GLFW code; the rest of src/viewer is plain C, unit-tested without a display.

CC      ?= cc
BUILD   ?= build
# Neither flag changes a floating-point result (rt never reads errno or FP
# exception flags); -fno-trapping-math lets the compiler turn the ternaries
# of the hot loops into branch-free min/max and blends: 5 % off a lecture-1
# frame on one thread, 3.5 % on two, bit-identical images (bench/README.md).
OPT     ?= -O2 -fno-math-errno -fno-trapping-math
SANITIZE ?=
# Warnings are errors in CI (CI=true) and under `make WERROR=1`.
WERROR  ?= $(if $(CI),1,)

comma := ,
SAN_FLAGS := -fsanitize=address$(comma)undefined
CPPFLAGS += -D_DEFAULT_SOURCE -Isrc -I/usr/include/stb -I/usr/include/cjson
CFLAGS   += -std=c17 $(OPT) -g -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes \
            -Wmissing-prototypes -pthread $(if $(WERROR),-Werror) \
            $(if $(SANITIZE),$(SAN_FLAGS) -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
LDFLAGS  += -pthread $(if $(SANITIZE),$(SAN_FLAGS))
CORE_LIBS := -lcjson -lstb -lassimp -lOpenEXRCore -lm
OSMESA_LIBS := -lOSMesa
TEST_LIBS := -lcriterion

CORE_SRC    := $(wildcard src/core/*.c src/core/*/*.c)
CLI_SRC     := $(wildcard src/cli/*.c)
FRONTEND_SRC := $(wildcard src/frontend/*.c)
VIEWER_ALL  := $(wildcard src/viewer/*.c)
VIEWER_GL   := $(filter src/viewer/gl_%.c,$(VIEWER_ALL))
VIEWER_MAIN := $(filter src/viewer/main.c,$(VIEWER_ALL))
VIEWER_PURE := $(filter-out $(VIEWER_GL) $(VIEWER_MAIN),$(VIEWER_ALL))
SHADERS     := $(wildcard shaders/*.vert shaders/*.frag)
TEST_SRC    := $(wildcard tests/test_*.c tests/reference/*.c)
DISPLAY_TEST_SRC := $(wildcard tests/display/test_*.c)

obj = $(patsubst %.c,$(BUILD)/obj/%.o,$(1))

CORE_OBJ   := $(call obj,$(CORE_SRC)) $(BUILD)/obj/gen/default_scene.o
CLI_OBJ    := $(call obj,$(CLI_SRC)) $(call obj,$(FRONTEND_SRC))
VIEWER_PURE_OBJ := $(call obj,$(VIEWER_PURE)) $(call obj,$(FRONTEND_SRC))
VIEWER_GL_OBJ   := $(call obj,$(VIEWER_GL)) $(if $(SHADERS),$(BUILD)/obj/gen/shaders.o)
TEST_OBJ   := $(call obj,$(TEST_SRC))

# ------------------------------------------------------------------ optional front ends
# build/rtview and build/rt-mpi are built only where their build would work,
# decided by compiling and linking a tiny program with exactly the flags their
# build uses: pkg-config knowing glfw3 or mpicc existing is not enough (OpenMPI's
# runtime without its headers has an mpicc but no mpi.h). Without them `make all`
# and `make run` build the rest. Goals that only install, clean or re-invoke make
# skip the probes (`run` and `test` re-invoke make after installing, so that the
# probes see what was just installed). tests/build/run.sh checks all this.
hash := \#
NO_PROBE_GOALS := clean deps deps-test deps-bench print-packages run test format meshes assets-hdri assets-gltf
PROBE := $(if $(filter-out $(NO_PROBE_GOALS),$(or $(MAKECMDGOALS),all)),1)
# probe HEADER,CALL,FLAGS: 1 if a program including HEADER and calling CALL compiles and links.
probe = $(shell printf '$(hash)include <$(1)>\nint main(void) { $(2); return 0; }\n' | \
          $(CC) -x c - -o /dev/null $(3) >/dev/null 2>&1 && echo 1)

GLFW_CFLAGS := $(if $(PROBE),$(shell pkg-config --cflags glfw3 2>/dev/null))
GLFW_LIBS   := $(if $(PROBE),$(shell pkg-config --libs glfw3 2>/dev/null)) -lGL
HAVE_GLFW   := $(strip $(if $(and $(PROBE),$(VIEWER_MAIN)),$(if $(shell pkg-config --exists glfw3 2>/dev/null && echo 1), \
                 $(call probe,GLFW/glfw3.h,glfwInit(); glClear(0),$(GLFW_CFLAGS) $(GLFW_LIBS)))))

HAVE_MPICC := $(if $(PROBE),$(shell command -v mpicc >/dev/null 2>&1 && echo 1))
MPI_CFLAGS := $(if $(HAVE_MPICC),$(shell mpicc -showme:compile 2>/dev/null))
MPI_LIBS   := $(if $(HAVE_MPICC),$(shell mpicc -showme:link 2>/dev/null))
HAVE_MPI   := $(if $(HAVE_MPICC),$(call probe,mpi.h,MPI_Init(0, 0); MPI_Finalize(),$(MPI_CFLAGS) $(MPI_LIBS)))

PROGRAMS  := $(BUILD)/rt $(if $(HAVE_GLFW),$(BUILD)/rtview) $(if $(HAVE_MPI),$(BUILD)/rt-mpi)

.PHONY: all run test test-unit test-sanitize test-display test-window bench bench-refs bench-cycles fuzz \
        fuzz-mesh fuzz-texture fuzz-environment fuzz-gltf fuzz-density bench-embree meshes assets-hdri assets-gltf \
        deps deps-test deps-bench print-packages clean format run-built test-build test-fresh
.DEFAULT_GOAL := all

all: $(PROGRAMS)

# ------------------------------------------------------------------ deps
# Debian packages, installed only when missing (apt-get as root, else sudo).
BUILD_PKGS := gcc libc6-dev make pkg-config libcjson-dev libstb-dev libassimp-dev libopenexr-dev
VIEWER_PKGS := libglfw3-dev libgl-dev
TEST_PKGS  := g++ clang libcriterion-dev libosmesa6-dev xvfb xauth xdotool libclang-rt-14-dev libopenmpi-dev openmpi-bin procps
BENCH_PKGS := povray gnuplot-nox valgrind libembree-dev
# Blender's Cycles, the independent reference renderer of `make bench-cycles` only.
CYCLES_PKGS := blender
define install_missing
	@missing=""; for p in $(1); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | \
	  grep -q "ok installed" || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then sudo=""; else sudo="sudo"; fi; \
	  $$sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -qq $$missing; \
	fi
endef
# The whole list, for .ci/run (which must install before make exists).
print-packages:
	@echo $(BUILD_PKGS) $(VIEWER_PKGS) $(TEST_PKGS)

deps:
	$(call install_missing,$(BUILD_PKGS) $(VIEWER_PKGS))
deps-test: deps
	$(call install_missing,$(TEST_PKGS))
deps-bench: deps
	$(call install_missing,$(BENCH_PKGS))

# ------------------------------------------------------------------ build
# Objects depend on the compile command itself, so that a change of CC, OPT
# or CI rebuilds them. The stamp is written when the Makefile is read, from
# the global flags only: written by a rule, it took the target-specific flags
# of whichever object asked for it first (rt-mpi's MPI_CFLAGS after
# `make test-mpi`), and the next `make` rebuilt everything. The MPI objects'
# own flags have their own stamp. `make -q` works (no FORCE).
# stamp FILE,TEXT: FILE holds TEXT, rewritten (new mtime) only when TEXT changes.
stamp = $(shell mkdir -p $(dir $(1)) && { echo '$(2)' | cmp -s - $(1) || echo '$(2)' > $(1); })
FLAGS_STAMP     := $(BUILD)/compile-command
MPI_FLAGS_STAMP := $(BUILD)/compile-command-mpi
$(call stamp,$(FLAGS_STAMP),$(CC) $(CPPFLAGS) $(CFLAGS))
$(if $(PROBE),$(call stamp,$(MPI_FLAGS_STAMP),$(MPI_CFLAGS)))

# The eight-wide BVH traversal, the four-wide sphere loop and the denoiser's
# AVX2 loops alone are compiled for AVX2; they run only where the CPU has it
# (src/core/internal/traverse.h, spheres_wide.h, denoise.h).
ifneq ($(filter x86_64 amd64,$(shell uname -m)),)
$(BUILD)/obj/src/core/geometry/traverse8.o: private CFLAGS += -mavx2
$(BUILD)/obj/src/core/geometry/spheres_avx2.o: private CFLAGS += -mavx2
$(BUILD)/obj/src/core/denoise/kernels_avx2.o: private CFLAGS += -mavx2
endif

# The denoiser's fixed-length loops (normal equations, predictions) vectorise
# at -O3 and not at -O2 (bench/README.md "Denoising"): same result for any
# thread count either way.
$(BUILD)/obj/src/core/denoise/%.o: private CFLAGS += -O3

$(BUILD)/obj/%.o: %.c $(FLAGS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -MMD -MP -c $< -o $@

$(BUILD)/tools/embed: tools/embed.c
	@mkdir -p $(@D)
	$(CC) -std=c17 -O1 -Wall -Wextra $< -o $@

$(BUILD)/obj/gen/default_scene.c: scenes/lecture1.json $(BUILD)/tools/embed
	@mkdir -p $(@D)
	$(BUILD)/tools/embed $< rt_default_scene_json > $@

# One C file with a function per shader: shader_<name>_<vert|frag>().
$(BUILD)/obj/gen/shaders.c: $(SHADERS) $(BUILD)/tools/embed
	@mkdir -p $(@D)
	@rm -f $@.tmp; for f in $(SHADERS); do \
	  n=$$(basename $$f | tr . _); \
	  $(BUILD)/tools/embed $$f shader_$$n | sed "s/embedded_data/data_$$n/g" >> $@.tmp; done; \
	mv $@.tmp $@

$(BUILD)/obj/gen/%.o: $(BUILD)/obj/gen/%.c
	$(CC) $(CPPFLAGS) $(filter-out -Wmissing-prototypes,$(CFLAGS)) -c $< -o $@

$(BUILD)/librt.a: $(CORE_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/rt: $(CLI_OBJ) $(BUILD)/librt.a
	$(CC) $(LDFLAGS) $^ $(CORE_LIBS) -o $@

$(BUILD)/rtview: $(call obj,$(VIEWER_MAIN)) $(VIEWER_PURE_OBJ) $(VIEWER_GL_OBJ) $(BUILD)/librt.a
	$(CC) $(LDFLAGS) $^ $(GLFW_LIBS) $(CORE_LIBS) -o $@

$(call obj,$(VIEWER_MAIN)): private CPPFLAGS += $(GLFW_CFLAGS)

# ------------------------------------------------------------------ rt-mpi
# build/rt-mpi, the MPI front end (src/mpi, docs/mpi.md), built only where
# OpenMPI builds (HAVE_MPI above); build/rt and the viewer never link MPI.
MPI_OBJ    := $(call obj,$(wildcard src/mpi/*.c))

$(MPI_OBJ): private CPPFLAGS += $(MPI_CFLAGS)
$(MPI_OBJ): $(MPI_FLAGS_STAMP)

$(BUILD)/rt-mpi: $(MPI_OBJ) $(call obj,$(FRONTEND_SRC)) $(BUILD)/librt.a
	$(CC) $(LDFLAGS) $^ $(MPI_LIBS) $(CORE_LIBS) -o $@

# mpirun with 1, 2 and 4 ranks on this machine (tests/mpi/run.sh).
.PHONY: test-mpi
test-mpi: $(if $(HAVE_MPI),$(BUILD)/rt-mpi $(BUILD)/rt)
	$(if $(HAVE_MPI),tests/mpi/run.sh $(BUILD),@echo "no working OpenMPI (mpicc with mpi.h): rt-mpi not built, its tests skipped")

# ------------------------------------------------------------------ run
# Installs first, then re-invokes make: the optional front ends are probed
# when the sub-make reads this file, after the install (probed by this make,
# a fresh machine's first `make run` had no viewer). The shipped scenes' data
# (meshes/) and the optional front ends never stop the run: a failure there is
# a warning, and the default scene still renders. RUN_ARGS go to rtview
# (e.g. RUN_ARGS='scenes/cornell.json'), not to the headless render.
RUN_ARGS ?=
run: deps
	@$(MAKE) --no-print-directory meshes || \
	  echo "rt: warning: meshes/ not prepared (scenes/bunny.json and million.json need it): retry with make meshes"
	@$(MAKE) --no-print-directory run-built

run-built: $(BUILD)/rt
	@$(MAKE) --no-print-directory all || \
	  echo "rt: warning: an optional front end (rtview, rt-mpi) did not build; running build/rt"
	@if [ -x $(BUILD)/rtview ] && { [ -n "$$DISPLAY" ] || [ -n "$$WAYLAND_DISPLAY" ]; }; then \
	  $(BUILD)/rtview $(RUN_ARGS); \
	else \
	  echo "rt: $(if $(HAVE_GLFW),no display,no viewer built (no working GLFW)): rendering the default scene headless to out.png"; \
	  $(BUILD)/rt render -o out.png --stats; \
	fi

# ------------------------------------------------------------------ tests
$(BUILD)/tests/rt_tests: $(TEST_OBJ) $(VIEWER_PURE_OBJ) $(BUILD)/librt.a
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $^ $(TEST_LIBS) $(CORE_LIBS) -o $@

$(BUILD)/tests/display_tests: $(call obj,$(DISPLAY_TEST_SRC)) $(VIEWER_PURE_OBJ) $(VIEWER_GL_OBJ) $(BUILD)/librt.a
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $^ $(TEST_LIBS) $(OSMESA_LIBS) $(CORE_LIBS) -o $@

# Tests find their scenes relative to the repository root.
TEST_JOBS ?= 2
test-unit: $(BUILD)/tests/rt_tests $(BUILD)/rt meshes assets-hdri assets-gltf
	RT_BIN=$(BUILD)/rt $(BUILD)/tests/rt_tests --jobs $(TEST_JOBS)

test-display: $(if $(DISPLAY_TEST_SRC),$(BUILD)/tests/display_tests)
	$(if $(DISPLAY_TEST_SRC),$(BUILD)/tests/display_tests --jobs 1,@echo "no display tests")

# The Makefile's own detection and rebuild rules, with fake tools in PATH
# (tests/build/run.sh: fast, offline). The slow real check, a fresh Debian 12
# chroot from the network (root), is `make test-fresh` (tests/build/fresh-debian.sh).
test-build: all
	tests/build/run.sh $(BUILD)

test-fresh:
	tests/build/fresh-debian.sh

test-window: all
	@if [ -x tests/window/run.sh ]; then tests/window/run.sh $(BUILD); else echo "no window test"; fi

# The same suite built with clang under AddressSanitizer + UndefinedBehaviorSanitizer.
# One job: with two, Criterion 2.4's runner process itself leaks 48 bytes
# (allocated and lost inside criterion_run_all_tests, no frame of ours) in
# most runs, and LeakSanitizer fails the suite for it; a suppression cannot
# single it out, since every test's stack passes through the runner too.
test-sanitize:
	$(MAKE) --no-print-directory CC=clang BUILD=build/sanitize SANITIZE=1 OPT=-O1 TEST_JOBS=1 test-unit

test: deps-test
	$(MAKE) --no-print-directory test-unit
	$(MAKE) --no-print-directory test-display
	$(MAKE) --no-print-directory test-window
	$(MAKE) --no-print-directory test-mpi
	$(MAKE) --no-print-directory test-build
	$(MAKE) --no-print-directory test-sanitize

# ------------------------------------------------------------------ bench, fuzz
BENCH_BIN := $(patsubst bench/%.c,$(BUILD)/bench/%,$(wildcard bench/*.c))
$(BENCH_BIN): $(BUILD)/bench/%: $(BUILD)/obj/bench/%.o $(BUILD)/librt.a
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $^ $(CORE_LIBS) -o $@

bench: deps-bench all $(BENCH_BIN)
	bench/run.sh $(BUILD)

# The data of scenes/bunny.json and scenes/million.json (and bench-embree):
# the bunny fetched from Debian (glmark2-data), the rest made by C tools
# (no Python needed); never committed. `make run` and `make test` prepare it.
meshes: meshes/bunny.obj meshes/checker.png meshes/million.ply
meshes/bunny.obj:
	scripts/fetch-meshes.sh meshes
meshes/checker.png: tools/make_checker.c | $(BUILD)/tools/make_checker
	@mkdir -p $(@D)
	$(BUILD)/tools/make_checker $@
meshes/million.ply: tools/make_million.c | $(BUILD)/tools/make_million
	@mkdir -p $(@D)
	$(BUILD)/tools/make_million $@
$(BUILD)/tools/make_checker: tools/make_checker.c
	@mkdir -p $(@D)
	$(CC) -std=c17 -O1 -Wall -Wextra -I/usr/include/stb $< -lstb -o $@
$(BUILD)/tools/make_million: tools/make_million.c
	@mkdir -p $(@D)
	$(CC) -std=c17 -O2 -ffp-contract=off -Wall -Wextra $< -lm -o $@
# scenes/lights.json is committed (60 KB); `make scenes/lights.json` writes it
# again from its generator.
scenes/lights.json: tools/make_lights_scene.c | $(BUILD)/tools/make_lights_scene
	$(BUILD)/tools/make_lights_scene $@
$(BUILD)/tools/make_lights_scene: tools/make_lights_scene.c
	@mkdir -p $(@D)
	$(CC) -std=c17 -O2 -ffp-contract=off -Wall -Wextra $< -lm -o $@

# The environment maps of scenes/sky.json (and the tests that read them):
# Blender's eight studio-light HDRIs from Debian's blender-data (CC0),
# rewritten losslessly from DWAB to ZIP by a small C++ tool (OpenEXR 3.1's
# C core cannot decompress DWA); never committed.
HDRI_NAMES := forest city courtyard interior night studio sunrise sunset
assets-hdri: $(foreach n,$(HDRI_NAMES),assets/hdri/$(n).exr)
$(foreach n,$(HDRI_NAMES),assets/hdri/$(n).exr) &: | $(BUILD)/tools/exr_rezip
	EXR_REZIP=$(BUILD)/tools/exr_rezip scripts/fetch-hdri.sh assets/hdri
$(BUILD)/tools/exr_rezip: tools/exr_rezip.cpp
	@mkdir -p $(@D)
	$(CXX) -std=c++17 -O1 -Wall -Wextra -I/usr/include/OpenEXR -I/usr/include/Imath $< -lOpenEXR -lImath -o $@

# The glTF 2.0 samples of assimp-testmodels (Debian) for tests/test_gltf.c and
# scenes/engine.json, in assets/glTF2/ (never committed; scripts/fetch-gltf.sh).
assets-gltf:
	scripts/fetch-gltf.sh assets

# Our BVH against Embree 3 on the same meshes and rays (docs/geometry.md).
$(BUILD)/bench/bench_embree: bench/embree/bench_embree.c $(BUILD)/librt.a
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $< $(BUILD)/librt.a $(CORE_LIBS) -lembree3 $(LDFLAGS) -o $@

$(BUILD)/bench/bvh_threshold: bench/embree/bvh_threshold.c $(BUILD)/librt.a
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $< $(BUILD)/librt.a $(CORE_LIBS) $(LDFLAGS) -o $@

bench-embree: deps-bench meshes $(BUILD)/bench/bench_embree $(BUILD)/bench/bvh_threshold
	$(BUILD)/bench/bench_embree meshes/bunny.obj meshes/million.ply | tee bench/embree/results.txt
	$(BUILD)/bench/bvh_threshold | tee bench/embree/threshold.txt

bench-refs: deps-bench all $(BENCH_BIN)
	bench/refs.sh $(BUILD)

# rt against Blender's Cycles on bench/cycles/scenes (bench/README.md, "Cycles"):
# SIZE, RT_SPP, CYCLES_SPP choose the renders; blender is installed only here.
bench-cycles: deps-bench all assets-hdri
	$(call install_missing,$(CYCLES_PKGS))
	bench/cycles/run.sh $(BUILD)

FUZZ_TIME ?= 60
# A mesh input that takes this long (s) is a loop: the seeds load in ms, the slowest
# input found in 50 minutes in 0.66 s under ASan (3 s gave a false alarm on a loaded host).
FUZZ_MESH_TIMEOUT ?= 5
CORE_HEADERS := $(wildcard src/core/*.h src/core/internal/*.h)
# Every harness tests/fuzz/fuzz_NAME.c is built the same way, with the whole core.
$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c $(CORE_SRC) $(BUILD)/obj/gen/default_scene.c $(CORE_HEADERS)
	@mkdir -p $(@D)
	clang $(CPPFLAGS) -std=c17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined $(filter %.c,$^) $(CORE_LIBS) -pthread -o $@

# The mesh loader (assimp behind our pre-checks); seeds: tests/scenes/geometry/fuzz-seed-*.
fuzz-mesh: deps-test $(BUILD)/fuzz/fuzz_mesh_load
	@mkdir -p $(BUILD)/fuzz/mesh-corpus
	@cp tests/scenes/geometry/fuzz-seed-* $(BUILD)/fuzz/mesh-corpus/
	LSAN_OPTIONS=suppressions=tests/fuzz/assimp.supp \
	  $(BUILD)/fuzz/fuzz_mesh_load -max_total_time=$(FUZZ_TIME) -max_len=4096 -timeout=$(FUZZ_MESH_TIMEOUT) $(BUILD)/fuzz/mesh-corpus

# Texture decoding (our header checks before stb_image); seeds: tests/scenes/textures/fuzz-seed-*.
# An allocation above 64 MB from 4 KB of input breaks the size checks.
fuzz-texture: deps-test $(BUILD)/fuzz/fuzz_texture_load
	@mkdir -p $(BUILD)/fuzz/texture-corpus
	@cp tests/scenes/textures/fuzz-seed-* $(BUILD)/fuzz/texture-corpus/
	$(BUILD)/fuzz/fuzz_texture_load -max_total_time=$(FUZZ_TIME) -max_len=4096 -timeout=$(FUZZ_MESH_TIMEOUT) \
	  -malloc_limit_mb=64 $(BUILD)/fuzz/texture-corpus

# Environment maps (our checks before stb_image and OpenEXR); seeds: tests/scenes/environment/.
fuzz-environment: deps-test $(BUILD)/fuzz/fuzz_environment_load
	@mkdir -p $(BUILD)/fuzz/environment-corpus
	@cp tests/scenes/environment/fuzz-seed-* $(BUILD)/fuzz/environment-corpus/
	$(BUILD)/fuzz/fuzz_environment_load -max_total_time=$(FUZZ_TIME) -max_len=4096 -timeout=$(FUZZ_MESH_TIMEOUT) \
	  -malloc_limit_mb=64 $(BUILD)/fuzz/environment-corpus
# Density grids (density_grid_load.c); seeds: tests/scenes/media/fuzz-seed-*.
fuzz-density: deps-test $(BUILD)/fuzz/fuzz_density_grid
	@mkdir -p $(BUILD)/fuzz/density-corpus
	@cp tests/scenes/media/fuzz-seed-* $(BUILD)/fuzz/density-corpus/
	$(BUILD)/fuzz/fuzz_density_grid -max_total_time=$(FUZZ_TIME) -max_len=4096 -timeout=$(FUZZ_MESH_TIMEOUT) \
	  -malloc_limit_mb=64 $(BUILD)/fuzz/density-corpus
# Whole glTF scenes (gltf_load.c); seeds: tests/scenes/gltf/fuzz-seed-* and
# the assimp-testmodels .glb with an embedded texture.
fuzz-gltf: deps-test assets-gltf $(BUILD)/fuzz/fuzz_gltf_load
	@mkdir -p $(BUILD)/fuzz/gltf-corpus
	@cp tests/scenes/gltf/fuzz-seed-* assets/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb $(BUILD)/fuzz/gltf-corpus/
	LSAN_OPTIONS=suppressions=tests/fuzz/assimp.supp \
	  $(BUILD)/fuzz/fuzz_gltf_load -max_total_time=$(FUZZ_TIME) -max_len=10000 -timeout=30 \
	  -dict=tests/fuzz/scene.dict $(BUILD)/fuzz/gltf-corpus

fuzz: deps-test $(BUILD)/fuzz/fuzz_scene_load
	@mkdir -p $(BUILD)/fuzz/corpus
	$(BUILD)/fuzz/fuzz_scene_load -max_total_time=$(FUZZ_TIME) -max_len=4096 -timeout=30 -dict=tests/fuzz/scene.dict \
	  $(BUILD)/fuzz/corpus scenes tests/scenes

format:
	clang-format -i src/*/*.c src/*/*.h src/core/*/*.c src/core/internal/*.h tests/*.c

clean:
	rm -rf build

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)

# The GGX energy table (src/core/internal/ggx_energy_table.h, committed, as
# sobol_tables.h is): E(μ, α) of the single-scattering lobe from rt's own
# microfacet.c, 32×32 entries of 65536 points each (about 10 s).
.PHONY: ggx-energy-table
$(BUILD)/tools/make_ggx_energy: tools/make_ggx_energy.c src/core/bsdf/microfacet.c src/core/internal/microfacet.h
	@mkdir -p $(@D)
	$(CC) -std=c17 -O2 -Wall -Wextra -D_DEFAULT_SOURCE -Isrc tools/make_ggx_energy.c src/core/bsdf/microfacet.c -lm -o $@
ggx-energy-table: $(BUILD)/tools/make_ggx_energy
	$(BUILD)/tools/make_ggx_energy > src/core/internal/ggx_energy_table.h.tmp
	mv src/core/internal/ggx_energy_table.h.tmp src/core/internal/ggx_energy_table.h

# plastic's coat albedo table (src/core/bsdf/coat_table.c): minutes of
# quadrature, so committed; rebuild it when microfacet.c or the coat changes.
.PHONY: coat-table
$(BUILD)/tools/gen_coat_table: tools/gen_coat_table.c $(BUILD)/librt.a
	@mkdir -p $(@D)
	$(CC) -std=c17 -O2 -Wall -Wextra -D_DEFAULT_SOURCE -Isrc tools/gen_coat_table.c $(BUILD)/librt.a -lm -o $@
coat-table: $(BUILD)/tools/gen_coat_table
	$(BUILD)/tools/gen_coat_table > src/core/bsdf/coat_table.c.tmp
	mv src/core/bsdf/coat_table.c.tmp src/core/bsdf/coat_table.c
