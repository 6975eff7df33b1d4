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
SOURCES = main.c $(GENERATED)/$(MODEL).c $(GENERATED)/$(MODEL)_rollout.c
EXE = $(OUT)/walk_$(MODEL)_$(REAL)

all: $(EXE)

# recipes print to stderr only, so that `make run > walk.csv` is the CSV alone
$(EXE): $(SOURCES) $(GENERATED)/$(MODEL).h $(GENERATED)/$(MODEL)_rollout.h
	@mkdir -p $(OUT)
	@echo "$(CC) $(CFLAGS) $(REAL_FLAGS) $(EXTRA_CFLAGS) ... -o $@" >&2
	@$(CC) $(CFLAGS) $(REAL_FLAGS) $(EXTRA_CFLAGS) -I$(GENERATED) -DZK_MODEL=$(MODEL) -DZK_MODEL_UPPER=$(UPPER) \
	'-DZK_MODEL_HEADER="$(MODEL)_rollout.h"' -o $@ $(SOURCES) -lm

run: $(EXE)
	@$(EXE) $(SECONDS)

clean:
	rm -f $(OUT)/walk_*_double $(OUT)/walk_*_float

.PHONY: all run clean
