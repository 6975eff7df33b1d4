# The closed loop without Python (main.c): one model's controller and rollout from its generated C.
#
#   make                          # articulated, double: ./walk_articulated_double
#   make MODEL=prismatic REAL=float run > walk.csv
#   make TARGET=arm MODEL=prismatic run > walk.csv    # Cortex-M4F, float, under QEMU (mps2-an386)
#
# MODEL: any model with a rollout (generated/MODEL_rollout.h); REAL: double or float. The sources are
# generated/MODEL.c and generated/MODEL_rollout.c, nothing else (libm).
#
# TARGET=arm (REAL float by default): arm-none-eabi-gcc for a Cortex-M4F with its single-precision FPU,
# newlib with semihosting (rdimon) for stdout, stderr and the argument, the start and memory map of
# QEMU's mps2-an386 (arm/startup.S, arm/mps2_an386.ld); `run` runs it in qemu-system-arm.
# (MODEL.c's CasADi shim is compiled only when zk_real is double, so a float build holds no double.)
# `make -s TARGET=arm flags` prints the compile flags, `link-flags` and `qemu-flags` the others
# (tests/c/test_arm_target.py and benchmarks/embedded_arm.py build and run with exactly these).
MODEL ?= articulated
TARGET ?= host
REAL ?= $(if $(filter arm,$(TARGET)),float,double)
SECONDS ?= 10
GENERATED ?= ../../generated
OUT ?= .
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic
FLOAT_FLAGS = -DZK_REAL=float -Wdouble-promotion -Wfloat-conversion
REAL_FLAGS = $(if $(filter float,$(REAL)),$(FLOAT_FLAGS),$(if $(filter double,$(REAL)),,$(error REAL must be double or float, not $(REAL))))
UPPER := $(shell echo $(MODEL) | tr a-z A-Z)
SOURCES = main.c $(GENERATED)/$(MODEL).c $(GENERATED)/$(MODEL)_rollout.c $(EXTRA_SOURCES)
ARM_CC ?= arm-none-eabi-gcc
ARM_CPU = -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
ARM_FLAGS = $(ARM_CPU) -ffunction-sections -fdata-sections
ARM_LDFLAGS = $(ARM_CPU) --specs=rdimon.specs -T $(CURDIR)/arm/mps2_an386.ld -Wl,--gc-sections $(CURDIR)/arm/startup.S
QEMU ?= qemu-system-arm
QEMU_FLAGS = -M mps2-an386 -nographic -monitor none -serial none
ifeq ($(TARGET),arm)
COMPILE = $(ARM_CC) $(CFLAGS) $(ARM_FLAGS) $(REAL_FLAGS)
LINK = $(ARM_LDFLAGS)
EXE = $(OUT)/walk_$(MODEL)_$(REAL)_arm.elf
RUN = $(QEMU) $(QEMU_FLAGS) -semihosting-config enable=on,target=native,arg=$(notdir $(EXE)),arg=$(SECONDS) -kernel $(EXE)
else ifeq ($(TARGET),host)
COMPILE = $(CC) $(CFLAGS) $(REAL_FLAGS)
LINK =
EXE = $(OUT)/walk_$(MODEL)_$(REAL)
RUN = $(EXE) $(SECONDS)
else
$(error TARGET must be host or arm, not $(TARGET))
endif

all: $(EXE)

# recipes print to stderr only, so that `make run > walk.csv` is the CSV alone
$(EXE): $(SOURCES) $(GENERATED)/$(MODEL).h $(GENERATED)/$(MODEL)_rollout.h
	@mkdir -p $(OUT)
	@echo "$(COMPILE) $(EXTRA_CFLAGS) ... -o $@" >&2
	@$(COMPILE) $(EXTRA_CFLAGS) -I$(GENERATED) -DZK_MODEL=$(MODEL) -DZK_MODEL_UPPER=$(UPPER) \
	'-DZK_MODEL_HEADER="$(MODEL)_rollout.h"' -o $@ $(SOURCES) $(LINK) -lm

run: $(EXE)
	@$(RUN)

flags:
	@echo $(COMPILE)

link-flags:
	@echo $(LINK)

qemu-flags:
	@echo $(QEMU) $(QEMU_FLAGS)

clean:
	rm -f $(OUT)/walk_*_double $(OUT)/walk_*_float $(OUT)/walk_*_arm.elf

.PHONY: all run flags link-flags qemu-flags clean
