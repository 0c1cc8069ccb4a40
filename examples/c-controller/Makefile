# Controller demo: a fixed-rate loop calling an hmd-emitted header.
#
#   make            emits paper_arm.h with the hmd command line (needs cargo), builds, runs
#   make BUILD=dir  builds in `dir`; a header already in `dir` is used as is
#                   (the codegen test emits it there with the codegen library)
#
# The header is `hmd emit-c --robot ../paper_arm.toml --order $(ORDER) --prefix arm`.

HMD ?= cargo run -q --release --bin hmd --
ORDER ?= 2
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror
BUILD ?= build

all: $(BUILD)/controller
	$(BUILD)/controller

$(BUILD)/controller: main.c $(BUILD)/paper_arm.h
	$(CC) $(CFLAGS) -I$(BUILD) main.c -o $@ -lm

$(BUILD)/paper_arm.h:
	mkdir -p $(BUILD)
	$(HMD) emit-c --robot ../paper_arm.toml --order $(ORDER) --prefix arm --out $@

clean:
	rm -rf build

.PHONY: all clean
