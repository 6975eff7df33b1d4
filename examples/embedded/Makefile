# The closed loop without Python (main.c): one model's controller and rollout from its generated C.
#
#   make                          # articulated, double: ./walk_articulated_double
#   make MODEL=prismatic REAL=float run > walk.csv
#
# MODEL: any model with a rollout (generated/MODEL_rollout.h); REAL: double or float. The sources are
# generated/MODEL.c and generated/MODEL_rollout.c, nothing else (libm).
MODEL ?= articulated
REAL ?= double
SECONDS ?= 10
GENERATED ?= ../../generated
OUT ?= .
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic
FLOAT_FLAGS = -DZK_REAL=float -Wdouble-promotion -Wfloat-conversion
REAL_FLAGS = $(if $(filter float,$(REAL)),$(FLOAT_FLAGS),$(if $(filter double,$(REAL)),,$(error REAL must be double or float, not $(REAL))))
UPPER := $(shell echo $(MODEL) | tr a-z A-Z)
# the runtime's sample cap, the manifest's top-level "max_samples" (derive/codegen/layouts.py owns it):
# main.c refuses a SECONDS needing more samples, as runtime.walk.horizon does; never typed here
MAX_SAMPLES = $(shell sed -n 's/^ "max_samples": \([0-9][0-9]*\),*$$/\1/p' $(GENERATED)/manifest.json)
SOURCES = main.c $(GENERATED)/$(MODEL).c $(GENERATED)/$(MODEL)_rollout.c
EXE = $(OUT)/walk_$(MODEL)_$(REAL)

all: $(EXE)

# recipes print to stderr only, so that `make run > walk.csv` is the CSV alone
$(EXE): $(SOURCES) $(GENERATED)/$(MODEL).h $(GENERATED)/$(MODEL)_rollout.h $(GENERATED)/manifest.json
	@mkdir -p $(OUT)
	$(if $(MAX_SAMPLES),,$(error no top-level "max_samples" in $(GENERATED)/manifest.json))
	@echo "$(CC) $(CFLAGS) $(REAL_FLAGS) $(EXTRA_CFLAGS) ... -o $@" >&2
	@$(CC) $(CFLAGS) $(REAL_FLAGS) $(EXTRA_CFLAGS) -I$(GENERATED) -DZK_MODEL=$(MODEL) -DZK_MODEL_UPPER=$(UPPER) \
	    -DZK_MAX_SAMPLES=$(MAX_SAMPLES) '-DZK_MODEL_HEADER="$(MODEL)_rollout.h"' -o $@ $(SOURCES) -lm

run: $(EXE)
	@$(EXE) $(SECONDS)

clean:
	rm -f $(OUT)/walk_*_double $(OUT)/walk_*_float

.PHONY: all run clean
