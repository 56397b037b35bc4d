# mmd -- Milliken Moment Diagrams by controlled simulation of plugin models.
#
#   make            build build/mmd and the shipped plugins (packages present)
#   make deps       install missing Debian packages (tools/install-deps)
#   make run        install missing Debian packages, build, draw the default MMD
#   make test       install missing packages, build, run every test
#   make san        the same tests under AddressSanitizer + UBSan (build-san/)
#   make bench      time the paper grid (tools/bench.sh); BASE=REV make bench:
#                   paired ratios against REV (tools/bench-base.sh)
#   make fuzz       each libFuzzer harness of tests/fuzz/ for FUZZ_SECONDS
#                   (default 60; FUZZ=name ... for some), clang, ASan + UBSan
#   make fuzz-regress  replay tests/fuzz/regress/ and the seed corpora
#   make fuzz-cov   line coverage of the seed corpora and the corpora the
#                   fuzz runs grew (llvm-cov), per file
#   make docs       docs/architecture.svg and every picture of docs/ from the
#                   current code (tools/docs-pictures)
#   make install    mmd, the shipped plugins and the plugin kit under PREFIX
#                   (default /usr/local; DESTDIR= for staging); make uninstall
#
# BUILD=dir puts every output in another folder (the sanitizer build does).

BUILD   ?= build
CC      ?= cc
OPT     ?= -O2
CFLAGS  ?= $(OPT) -g
WARN     = -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
           -Wno-missing-field-initializers
CPPFLAGS = -std=c11 -D_DEFAULT_SOURCE -I. -Iplugins/common -Ihost
ifeq ($(SAN),1)
CFLAGS  += -fsanitize=address,undefined -fno-omit-frame-pointer
LDFLAGS += -fsanitize=address,undefined
endif

PLPLOT_CFLAGS := $(shell pkg-config --cflags plplot cairo libpng 2>/dev/null)
PLPLOT_LIBS   := $(shell pkg-config --libs plplot libpng 2>/dev/null || echo -lplplot -lpng16)
FMU_CFLAGS    := $(shell pkg-config --cflags libzip libxml-2.0 nettle 2>/dev/null)
FMU_LIBS      := $(shell pkg-config --libs libzip libxml-2.0 nettle 2>/dev/null || echo -lzip -lxml2 -lnettle)
SUNDIALS_LIBS  = -lsundials_cvode -lsundials_kinsol -lsundials_nvecserial \
                 -lsundials_sunmatrixdense -llapack -lblas
# libzip and libxml2 (FMU_LIBS) are not linked: the FMI bridge loads them
# when it opens its first FMU (host/model/fmu/fmu_libs.c).  LAPACK is: every
# solver factors with it (solve/linsol.c), and libgfortran's constructor,
# run by a dlopen, exits on a failed allocation.
HOST_LIBS      = $(SUNDIALS_LIBS) -lnlopt -linih -lcjson $(PLPLOT_LIBS) -lnettle -lpthread -lm

# mmd-mpi (the MPI farm of `mmd sweep`) is built when mpicc is there, so
# the plain build needs no MPI.
MPICC   ?= mpicc
MPI_BIN := $(if $(shell command -v $(MPICC) 2>/dev/null),$(BUILD)/mmd-mpi)

HOST_SRC   := $(filter-out host/cli/main.c host/study/study_mpi.c,$(shell find host -name '*.c' | LC_ALL=C sort))
HOST_OBJ   := $(HOST_SRC:%.c=$(BUILD)/obj/%.o) $(BUILD)/obj/gen/sdk_files.o \
              $(BUILD)/obj/gen/version.o $(BUILD)/obj/gen/report_assets.o
COMMON_SRC := $(wildcard plugins/common/*.c)
COMMON_OBJ := $(COMMON_SRC:%.c=$(BUILD)/obj/%.o) $(BUILD)/obj/gen/embedded.o
PLUGINS    := $(filter-out common,$(notdir $(wildcard plugins/*)))
PLUGIN_SO  := $(PLUGINS:%=$(BUILD)/plugins/%.so)
TIRE_FILES := $(wildcard vehicles/tires/*.tir)
TEST_SRC   := $(wildcard tests/test_*.c)
TEST_BIN   := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
TESTPLUG_SRC := $(wildcard tests/plugins/*.c)
TESTPLUG_SO  := $(TESTPLUG_SRC:tests/plugins/%.c=$(BUILD)/tests/plugins/%.so)
TESTFMU      := $(BUILD)/tests/fmu/.built

# The version of this build (mmd --version, run.json): `git describe` of the
# checkout, else the VERSION file of a source tree without git.
MMD_VERSION := $(or $(shell test -e .git && git describe --always --dirty 2>/dev/null),\
                    $(shell cat VERSION 2>/dev/null),unknown)

.PHONY: all tests run test check san strict bench deps clean install uninstall docs FORCE \
        fuzz fuzz-build fuzz-bins fuzz-regress fuzz-cov
all: $(BUILD)/mmd $(PLUGIN_SO) $(MPI_BIN)
tests: all $(TEST_BIN) $(TESTPLUG_SO) $(TESTFMU) $(BUILD)/tests/failalloc.so $(BUILD)/tools/layers

deps:
	@tools/install-deps

# run, test, san and bench install first and then build in a sub-make, so
# every $(shell pkg-config ...) above is evaluated after the install (on a
# fresh machine pkg-config and the -dev packages are not there yet).
run: deps
	@$(MAKE) --no-print-directory all
	$(BUILD)/mmd diagram -o out/bigcar-70kph

test: deps
	@$(MAKE) --no-print-directory tests
	@BUILD=$(BUILD) tools/run-tests $(TEST_BIN)

check: test

san: deps
	LSAN_OPTIONS=suppressions=$(CURDIR)/tools/lsan.supp:print_suppressions=0 \
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	$(MAKE) --no-print-directory BUILD=build-san SAN=1 OPT=-O1 test

# make strict: mmd and the plugins under stricter warnings, as errors (CI).
STRICT_WARN = -Wconversion -Wcast-qual -Wwrite-strings -Wundef \
              -Wdouble-promotion -Wformat=2 -Wpointer-arith -Wcast-align \
              -Werror
strict: deps
	@$(MAKE) --no-print-directory BUILD=build-strict WARN="$(WARN) $(STRICT_WARN)" all

# BASE=REV make bench: this build against REV, built in a temporary
# worktree, in paired interleaved runs (tools/bench-base.sh), instead of the
# tables of tools/bench.sh.
bench: deps
	@$(MAKE) --no-print-directory all $(TESTFMU) $(BUILD)/tests/plugins/fmu_twin.so \
	  $(BUILD)/tests/plugins/fault_hang.so
	@if [ -n "$(BASE)" ]; then BUILD=$(BUILD) BASE=$(BASE) tools/bench-base.sh; \
	 else BUILD=$(BUILD) tools/bench.sh; fi

clean:
	rm -rf build build-san build-strict build-fuzz build-fuzz-cov

# The layer order of host/ (host/LAYERS), checked by test_layers and drawn
# into docs/architecture.svg by `make docs`, which also draws every picture
# of docs/ from the current code (tools/docs-pictures; test_docs_pictures
# fails when one is stale).
$(BUILD)/tools/layers: tools/layers.c
	@mkdir -p $(dir $@)
	$(CC) -std=c11 $(CFLAGS) $(WARN) $< -o $@ $(LDFLAGS)

docs: $(BUILD)/tools/layers all
	$(BUILD)/tools/layers svg > docs/architecture.svg
	tools/docs-pictures $(BUILD)

# The installed layout.  mmd finds the shipped plugins in
# <dir of mmd>/../lib/mmd/plugins (after MMD_PLUGIN_PATH) and the shipped
# scenarios and vehicle files by name in <dir of mmd>/../share/mmd; a vendor's plugin
# builds with `pkg-config --cflags mmd-plugin` and installs into its
# plugindir variable.
PREFIX  ?= /usr/local
DESTDIR ?=
ABI_VERSION := $(shell sed -n 's/^\#define MMD_ABI_VERSION_MAJOR //p' plugin-api.h).$(shell sed -n 's/^\#define MMD_ABI_VERSION_MINOR //p' plugin-api.h)
I_BIN    = $(DESTDIR)$(PREFIX)/bin
I_PLUG   = $(DESTDIR)$(PREFIX)/lib/mmd/plugins
I_INC    = $(DESTDIR)$(PREFIX)/include/mmd
I_PC     = $(DESTDIR)$(PREFIX)/lib/pkgconfig
I_TMPL   = $(DESTDIR)$(PREFIX)/share/mmd/template
I_DATA   = $(DESTDIR)$(PREFIX)/share/mmd
DATA_VEH  := $(wildcard vehicles/*.ini) vehicles/README.md
DATA_TIRE := $(wildcard vehicles/tires/*)
DATA_SCEN := $(wildcard scenarios/*.ini)

install: all
	install -d $(I_BIN) $(I_PLUG) $(I_INC) $(I_PC) $(I_TMPL)
	install -m 755 $(BUILD)/mmd $(MPI_BIN) $(I_BIN)/
	install -m 755 $(PLUGIN_SO) $(I_PLUG)/
	install -m 644 plugin-api.h $(I_INC)/plugin-api.h
	install -m 644 plugins/template/template.c $(I_TMPL)/template.c
	install -d $(I_DATA)/vehicles/tires $(I_DATA)/scenarios
	install -m 644 $(DATA_VEH) $(I_DATA)/vehicles/
	install -m 644 $(DATA_TIRE) $(I_DATA)/vehicles/tires/
	install -m 644 $(DATA_SCEN) $(I_DATA)/scenarios/
	printf '%s\n' 'prefix=$(PREFIX)' 'includedir=$${prefix}/include/mmd' \
	  'plugindir=$${prefix}/lib/mmd/plugins' \
	  'templatedir=$${prefix}/share/mmd/template' '' \
	  'Name: mmd-plugin' \
	  'Description: ABI for mmd vehicle-model plugins (plugin-api.h)' \
	  'Version: $(ABI_VERSION)' 'Cflags: -I$${includedir}' > $(I_PC)/mmd-plugin.pc

uninstall:
	rm -f $(I_BIN)/mmd $(I_BIN)/mmd-mpi $(PLUGINS:%=$(I_PLUG)/%.so) $(I_INC)/plugin-api.h \
	  $(I_PC)/mmd-plugin.pc $(I_TMPL)/template.c \
	  $(DATA_VEH:%=$(I_DATA)/%) $(DATA_TIRE:%=$(I_DATA)/%) $(DATA_SCEN:%=$(I_DATA)/%)
	-rmdir $(I_PLUG) $(DESTDIR)$(PREFIX)/lib/mmd $(I_INC) $(I_TMPL) \
	  $(I_DATA)/vehicles/tires $(I_DATA)/vehicles $(I_DATA)/scenarios \
	  $(DESTDIR)$(PREFIX)/share/mmd 2>/dev/null

# A plain `make` before the packages are there stops here with what to do,
# not with a missing header.
NEED_PKGS = $(if $(and $(PLPLOT_CFLAGS),$(FMU_CFLAGS)),,$(error pkg-config finds no \
plplot/cairo/libpng/libzip/libxml-2.0/nettle: run `make deps` (tools/install-deps) first, or use \
`make run` / `make test`))

# Host: everything but main.c goes into a static library the tests link.
# -MMD -MP: each object depends on the headers it includes, no more.
$(BUILD)/obj/host/%.o: host/%.c
	$(NEED_PKGS)@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(PLPLOT_CFLAGS) $(FMU_CFLAGS) $(WARN) -MMD -MP -c $< -o $@

# The template compiled into mmd, for `mmd plugin new` (host/plugin/sdk_files.h).
$(BUILD)/gen/sdk_files.c: plugins/template/template.c tools/embed-files.sh
	@mkdir -p $(dir $@)
	EMBED_HEADER=plugin/sdk_files.h EMBED_STRUCT=mmd_sdk_file EMBED_TABLE=mmd_sdk_files \
	  tools/embed-files.sh $@ plugins/template/template.c

$(BUILD)/obj/gen/sdk_files.o: $(BUILD)/gen/sdk_files.c host/plugin/sdk_files.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

# report.html's script and style sheet compiled into mmd (host/report/report_assets.h).
REPORT_ASSETS := host/report/report.js host/report/report.css
$(BUILD)/gen/report_assets.c: $(REPORT_ASSETS) tools/embed-files.sh
	@mkdir -p $(dir $@)
	EMBED_HEADER=report/report_assets.h EMBED_STRUCT=mmd_report_asset EMBED_TABLE=mmd_report_assets \
	  tools/embed-files.sh $@ $(REPORT_ASSETS)

$(BUILD)/obj/gen/report_assets.o: $(BUILD)/gen/report_assets.c host/report/report_assets.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

# base/version.h's mmd_version(), rewritten only when the version changed.
$(BUILD)/gen/version.c: FORCE
	@mkdir -p $(dir $@)
	@printf '%s\n' '#include "base/version.h"' \
	  'const char *mmd_version(void) { return "$(MMD_VERSION)"; }' > $@.tmp
	@if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv $@.tmp $@; fi

$(BUILD)/obj/gen/version.o: $(BUILD)/gen/version.c host/base/version.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(BUILD)/libmmdhost.a: $(HOST_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/mmd: $(BUILD)/obj/host/cli/main.o $(BUILD)/libmmdhost.a
	$(CC) $(LDFLAGS) $^ -o $@ $(HOST_LIBS)

$(BUILD)/obj/mpi/study_mpi.o: host/study/study_mpi.c
	@mkdir -p $(dir $@)
	$(MPICC) $(CPPFLAGS) $(CFLAGS) $(WARN) -MMD -MP -c $< -o $@

$(BUILD)/mmd-mpi: $(BUILD)/obj/mpi/study_mpi.o $(BUILD)/libmmdhost.a
	$(MPICC) $(LDFLAGS) $^ -o $@ $(HOST_LIBS)

# Plugins: position-independent, only mmd_model_get exported.
PIC = -fPIC -fvisibility=hidden

$(BUILD)/obj/plugins/%.o: plugins/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) $(PIC) -MMD -MP -c $< -o $@

$(BUILD)/gen/embedded.c: $(TIRE_FILES) tools/embed-files.sh
	@mkdir -p $(dir $@)
	tools/embed-files.sh $@ $(TIRE_FILES)

$(BUILD)/obj/gen/embedded.o: $(BUILD)/gen/embedded.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(PIC) -c $< -o $@

$(BUILD)/libmmdplug.a: $(COMMON_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

# One link rule per plugin folder: its own objects plus the shared library.
define plugin_rule
$(BUILD)/plugins/$(1).so: $(patsubst %.c,$(BUILD)/obj/%.o,$(wildcard plugins/$(1)/*.c)) $(BUILD)/libmmdplug.a
	@mkdir -p $$(dir $$@)
	$$(CC) $$(LDFLAGS) -shared $$^ -o $$@ -lm
endef
$(foreach p,$(PLUGINS),$(eval $(call plugin_rule,$(p))))

# Tests: one Criterion binary per tests/test_*.c, linking host and plugin
# libraries; tests/plugins/*.c are small (often broken on purpose) plugins.
$(BUILD)/obj/tests/%.o: tests/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(PLPLOT_CFLAGS) $(WARN) -Wno-missing-prototypes -DBUILD_DIR='"$(BUILD)"' -MMD -MP -c $< -o $@

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(BUILD)/libmmdhost.a $(BUILD)/libmmdplug.a
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) $^ -o $@ -lcriterion $(HOST_LIBS)

# The old template's stack overflow must abort, not pass unseen.
$(BUILD)/tests/plugins/template_extra.so: CFLAGS += -fstack-protector-all

# test_oom's LD_PRELOAD library: the Nth allocation fails.
$(BUILD)/tests/failalloc.so: tests/oom/failalloc.c
	@mkdir -p $(dir $@)
	$(CC) -std=c11 -O1 -g -fPIC -shared $< -o $@ -ldl

$(BUILD)/tests/plugins/%.so: tests/plugins/%.c $(wildcard tests/plugins/*.h) $(wildcard tests/fmu/*.h) plugin-api.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(PIC) -shared $< -o $@ -lm

# Test FMUs (tests/fmu/): the bicycle of tests/fmu/bicycle.h behind FMI 2.0
# with mmd's names and with a vendor's, behind FMI 3.0 with mmd's names, and archives broken on purpose,
# packed by tests/fmu/mkfmu (libzip) through tests/fmu/build.sh.
$(BUILD)/tests/fmu/mkfmu: tests/fmu/mkfmu.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(FMU_CFLAGS) $(WARN) -Wno-missing-prototypes $< -o $@ $(LDFLAGS) $(FMU_LIBS)

$(BUILD)/tests/fmu/bicycle.so: tests/fmu/bicycle_fmu.c tests/fmu/bicycle.h host/model/fmu/fmi2.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(PIC) -shared \
	  -DGUID='"{mmd-test-bicycle-1}"' $< -o $@ -lm

$(BUILD)/tests/fmu/vendorcar.so: tests/fmu/bicycle_fmu.c tests/fmu/bicycle.h host/model/fmu/fmi2.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(PIC) -shared \
	  -DVENDOR -DGUID='"{mmd-test-vendor-1}"' $< -o $@ -lm

$(BUILD)/tests/fmu/once.so: tests/fmu/bicycle_fmu.c tests/fmu/bicycle.h host/model/fmu/fmi2.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(PIC) -shared \
	  -DONCE -DGUID='"{mmd-test-bicycle-1}"' $< -o $@ -lm

$(BUILD)/tests/fmu/bicycle3.so: tests/fmu/bicycle_fmu3.c tests/fmu/bicycle.h host/model/fmu/fmi3.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(PIC) -shared \
	  -DTOKEN='"{mmd-test-bicycle3-1}"' $< -o $@ -lm

$(BUILD)/tests/fmu/bicycle3cs.so: tests/fmu/bicycle_fmu3.c tests/fmu/bicycle.h host/model/fmu/fmi3.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(PIC) -shared \
	  -DCOSIM -DTOKEN='"{mmd-test-bicycle3-1}"' $< -o $@ -lm

# Co-Simulation (and both interfaces): bicycle_fmu.c -DCOSIM, with the
# variants without the FMU state, with a fixed step, with a Discard band.
$(BUILD)/tests/fmu/bicyclecs.so: tests/fmu/bicycle_fmu.c tests/fmu/bicycle.h host/model/fmu/fmi2.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(PIC) -shared \
	  -DCOSIM -DGUID='"{mmd-test-bicycle-1}"' $< -o $@ -lm

$(BUILD)/tests/fmu/vendorcarcs.so: tests/fmu/bicycle_fmu.c tests/fmu/bicycle.h host/model/fmu/fmi2.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(PIC) -shared \
	  -DVENDOR -DCOSIM -DGUID='"{mmd-test-vendor-1}"' $< -o $@ -lm

$(BUILD)/tests/fmu/bicyclecs_%.so: tests/fmu/bicycle_fmu.c tests/fmu/bicycle.h host/model/fmu/fmi2.h
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(PIC) -shared \
	  -DCOSIM -D$(shell echo $* | tr a-z A-Z) -DGUID='"{mmd-test-bicycle-1}"' $< -o $@ -lm

TESTFMU_SO := $(BUILD)/tests/fmu/bicycle.so $(BUILD)/tests/fmu/vendorcar.so $(BUILD)/tests/fmu/bicycle3.so \
              $(BUILD)/tests/fmu/once.so $(BUILD)/tests/fmu/bicyclecs.so \
              $(BUILD)/tests/fmu/bicyclecs_nostate.so $(BUILD)/tests/fmu/bicyclecs_fixed.so \
              $(BUILD)/tests/fmu/bicyclecs_band.so $(BUILD)/tests/fmu/bicyclecs_crashband.so \
              $(BUILD)/tests/fmu/bicyclecs_hangband.so $(BUILD)/tests/fmu/bicycle3cs.so \
              $(BUILD)/tests/fmu/vendorcarcs.so
$(TESTFMU): tests/fmu/build.sh $(wildcard tests/fmu/*.xml tests/fmu/*.ini) \
            $(BUILD)/tests/fmu/mkfmu $(TESTFMU_SO)
	tests/fmu/build.sh $(BUILD)/tests/fmu $(BUILD)/tests/fmu/mkfmu $(TESTFMU_SO)
	@touch $@

# Fuzzing (tests/fuzz/, tools/fuzz): each tests/fuzz/fuzz_NAME.c is a
# libFuzzer harness.  The host and plugins/common are compiled again by
# clang into build-fuzz/ with ASan, UBSan (every report fatal) and the
# fuzzer's coverage; the plugin and the test FMUs the harnesses read are
# built plainly into build-fuzz/plain/ (never instrumented: they are the
# fixed surroundings, not the target).  build-fuzz-cov/ is the same with
# clang's source coverage instead, for `make fuzz-cov`.
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_BUILD   ?= build-fuzz
FUZZ_NAMES   := $(patsubst tests/fuzz/fuzz_%.c,%,$(wildcard tests/fuzz/fuzz_*.c))
FUZZ        ?= $(FUZZ_NAMES)
FUZZ_SAN     = -fsanitize=address,undefined -fno-sanitize-recover=all \
               -fno-omit-frame-pointer
FUZZ_INSTR  ?= $(FUZZ_SAN) -fsanitize=fuzzer-no-link
FUZZ_LINK   ?= $(FUZZ_SAN) -fsanitize=fuzzer
# The FMU harnesses stub the FMU binary's dlopen (tests/fuzz/fuzz_fmu.h).
FUZZ_WRAP    = $(if $(filter fmu_archive fmu_map,$(1)),-Wl$(comma)--wrap=dlopen)
comma       := ,

fuzz-build: deps
	@$(MAKE) --no-print-directory BUILD=$(FUZZ_BUILD)/plain \
	  $(FUZZ_BUILD)/plain/plugins/bicycle3dof.so $(FUZZ_BUILD)/plain/tests/fmu/.built
	@$(MAKE) --no-print-directory BUILD=$(FUZZ_BUILD) CC=$(FUZZ_CC) \
	  CFLAGS="-O1 -g $(FUZZ_INSTR)" fuzz-bins

fuzz-bins: $(FUZZ_NAMES:%=$(BUILD)/fuzz/fuzz_%)

$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c $(wildcard tests/fuzz/*.h) $(BUILD)/libmmdhost.a $(BUILD)/libmmdplug.a
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -O1 -g $(FUZZ_LINK) $(FMU_CFLAGS) $(WARN) -Wno-missing-prototypes \
	  -DFUZZ_PLUGIN='"$(CURDIR)/$(BUILD)/plain/plugins/bicycle3dof.so"' \
	  -DFUZZ_FMU_DIR='"$(CURDIR)/$(BUILD)/plain/tests/fmu"' \
	  $< $(BUILD)/libmmdhost.a $(BUILD)/libmmdplug.a -o $@ \
	  $(call FUZZ_WRAP,$*) $(HOST_LIBS) -ldl

fuzz: fuzz-build
	@FUZZ_BUILD=$(FUZZ_BUILD) tools/fuzz run $(FUZZ_SECONDS) $(FUZZ)

fuzz-regress: fuzz-build
	@FUZZ_BUILD=$(FUZZ_BUILD) tools/fuzz regress $(FUZZ)

fuzz-cov:
	@$(MAKE) --no-print-directory FUZZ_BUILD=build-fuzz-cov \
	  FUZZ_INSTR="-fprofile-instr-generate -fcoverage-mapping" \
	  FUZZ_LINK="-fprofile-instr-generate -fcoverage-mapping -fsanitize=fuzzer" fuzz-build
	@FUZZ_BUILD=build-fuzz-cov tools/fuzz cov $(FUZZ)

# The headers each object included when it was last compiled (-MMD -MP).
-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
