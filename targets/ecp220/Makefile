# ECP 220 target: DBC-generated frame code, driver, controller app, plant emulator, offline
# simulator, fault injector. Everything is built into $(OUT); generated C is never committed.
#   make -C targets/ecp220            static binaries for the rig (needs mptsc-gen)
#   make -C targets/ecp220 probe      host tool of the DBC test (needs only cantools)
ROOT      := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/../..)
BUILD     ?= $(ROOT)/build
OUT       ?= $(BUILD)/ecp220
VENV      ?= $(ROOT)/.venv
CANTOOLS  ?= $(VENV)/bin/cantools
MPTSC_GEN ?= $(VENV)/bin/mptsc-gen
SPEC      ?= $(ROOT)/examples/ecp220.yaml
CC        ?= gcc

SRC  := $(ROOT)/targets/ecp220/src
DBC  := $(ROOT)/targets/ecp220/ecp220.dbc
GEN  := $(OUT)/gen
MPT  := $(OUT)/mptsc
OBJ  := $(OUT)/obj

WARN    := -std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Wshadow -Werror
CFLAGS  ?= -O2
CPPFLAGS := -D_DEFAULT_SOURCE -I$(SRC) -I$(GEN) -I$(MPT)
LDSTATIC := -static
LDLIBS  := -lm

DRIVER  := ecp220_frames ecp220_e2e ecp220_can
PLANT   := ecp220_plant_model ecp220_plant_io
CTL     := ecp220_loop ecp220_mptsc

BINS := $(OUT)/ecp220_ctl $(OUT)/ecp220_plant $(OUT)/ecp220_inject $(OUT)/ecp220_sim \
        $(OUT)/ecp220_ctl_est $(OUT)/ecp220_sim_est

# The same controller with an input-disturbance estimator (offset-free tracking against the
# emulator's --inertia-scale / --extra-coulomb): the spec plus one block, built by a second
# run of this Makefile in its own directory, since the app's objects depend on ctl_t's layout.
EST_OUT     := $(OUT)/estimator
EST_SPEC    := $(EST_OUT)/spec/ecp220.yaml
DISTURBANCE ?= {enter: input, range: [-0.5, 0.5], gain: auto, pole: 0.8}

.PHONY: all probe frames mptsc clean FORCE
all: $(BINS)
probe: $(OUT)/ecp220_dbc_probe
frames: $(GEN)/ecp220_frames.c
mptsc: $(MPT)/ecp220_mptsc.c

# cantools runs at build time so the DBC stays the single source of the frame layout.
$(GEN)/ecp220_frames.c $(GEN)/ecp220_frames.h: $(DBC)
	@mkdir -p $(GEN)
	$(CANTOOLS) generate_c_source --database-name ecp220_frames --use-round -o $(GEN) $(DBC)

# Regenerated whenever the spec or the generator (its code, templates, runtime) changes.
GEN_INPUTS := $(wildcard $(ROOT)/generator/mptsc_gen/*.py $(ROOT)/templates/*/*.j2 \
                         $(ROOT)/templates/*.j2 $(ROOT)/runtime/*.h)
$(MPT)/ecp220_mptsc.c $(MPT)/ecp220_mptsc.h: $(SPEC) $(GEN_INPUTS)
	@mkdir -p $(MPT)
	@test -x $(MPTSC_GEN) || { echo "$(MPTSC_GEN) not found: run 'make setup' first"; exit 1; }
	$(MPTSC_GEN) $(SPEC) -o $(MPT) >/dev/null
	@test -f $(MPT)/ecp220_mptsc.c -a -f $(MPT)/ecp220_mptsc.h || \
	    { echo "mptsc-gen did not write ecp220_mptsc.[ch] into $(MPT)"; exit 1; }

$(OBJ)/ecp220_frames.o: $(GEN)/ecp220_frames.c
	@mkdir -p $(OBJ)
	$(CC) $(WARN) $(CFLAGS) $(CPPFLAGS) -c $< -o $@
$(OBJ)/ecp220_mptsc.o: $(MPT)/ecp220_mptsc.c
	@mkdir -p $(OBJ)
	$(CC) $(WARN) $(CFLAGS) $(CPPFLAGS) -c $< -o $@
# Sources that include the controller header wait for it to be generated.
$(OBJ)/ecp220_loop.o $(OBJ)/ecp220_ctl.o $(OBJ)/ecp220_sim.o: $(MPT)/ecp220_mptsc.h
$(OBJ)/%.o: $(SRC)/%.c $(GEN)/ecp220_frames.h
	@mkdir -p $(OBJ)
	$(CC) $(WARN) $(CFLAGS) $(CPPFLAGS) -MMD -MP -c $< -o $@

objs = $(addprefix $(OBJ)/,$(addsuffix .o,$(1)))

$(OUT)/ecp220_ctl: $(call objs,ecp220_ctl ecp220_rt $(CTL) $(DRIVER) ecp220_plant_model)
	$(CC) $(LDSTATIC) -o $@ $^ $(LDLIBS)
$(OUT)/ecp220_plant: $(call objs,ecp220_plant ecp220_rt $(PLANT) $(DRIVER))
	$(CC) $(LDSTATIC) -o $@ $^ $(LDLIBS)
$(OUT)/ecp220_inject: $(call objs,ecp220_inject $(DRIVER))
	$(CC) $(LDSTATIC) -o $@ $^ $(LDLIBS)
$(OUT)/ecp220_sim: $(call objs,ecp220_sim $(CTL) $(PLANT) $(DRIVER))
	$(CC) $(LDSTATIC) -o $@ $^ $(LDLIBS)
$(OUT)/ecp220_dbc_probe: $(call objs,ecp220_dbc_probe $(DRIVER))
	$(CC) -o $@ $^ $(LDLIBS)

$(EST_SPEC): $(SPEC) $(lastword $(MAKEFILE_LIST))
	@mkdir -p $(dir $@)
	{ cat $(SPEC); printf '\ndisturbance: %s\n' '$(DISTURBANCE)'; } > $@
$(OUT)/ecp220_ctl_est $(OUT)/ecp220_sim_est: $(EST_SPEC) FORCE
	$(MAKE) -s OUT=$(EST_OUT) SPEC=$(EST_SPEC) $(EST_OUT)/ecp220_ctl $(EST_OUT)/ecp220_sim
	cp -p $(EST_OUT)/ecp220_ctl $(OUT)/ecp220_ctl_est
	cp -p $(EST_OUT)/ecp220_sim $(OUT)/ecp220_sim_est
FORCE:

clean:
	rm -rf $(OUT)

-include $(wildcard $(OBJ)/*.d)
