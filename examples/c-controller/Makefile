# Controller demo: a fixed-rate loop calling an hmd-emitted header.
#
#   make            emits paper_arm.h with the hmd command line (needs cargo), builds, runs
#   make BUILD=dir  builds in `dir`; a header already in `dir` is used as is
#                   (the codegen test emits it there with the codegen library)
#   make float      the same in single precision, size-optimized as for a
#                   microcontroller with a single-precision FPU: the header emitted with
#                   `--scalar float` in $(BUILD)/float, compiled with -Os
#
# The header is `hmd emit-c --robot ../paper_arm.toml --order $(ORDER) --prefix arm`.

HMD ?= cargo run -q --release --bin hmd --
ORDER ?= 2
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror
FLOAT_CFLAGS ?= -std=c99 -Os -Wall -Wextra -Wpedantic -Werror
BUILD ?= build

all: $(BUILD)/controller
	$(BUILD)/controller

$(BUILD)/controller: main.c $(BUILD)/paper_arm.h
	$(CC) $(CFLAGS) -I$(BUILD) main.c -o $@ -lm

$(BUILD)/paper_arm.h:
	mkdir -p $(BUILD)
	$(HMD) emit-c --robot ../paper_arm.toml --order $(ORDER) --prefix arm --out $@

float: $(BUILD)/float/controller
	$(BUILD)/float/controller

$(BUILD)/float/controller: main.c $(BUILD)/float/paper_arm.h
	$(CC) $(FLOAT_CFLAGS) -I$(BUILD)/float main.c -o $@ -lm

$(BUILD)/float/paper_arm.h:
	mkdir -p $(BUILD)/float
	$(HMD) emit-c --robot ../paper_arm.toml --order $(ORDER) --prefix arm --scalar float --out $@

clean:
	rm -rf build

.PHONY: all float clean
