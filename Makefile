# frugal — top-level entry points. `make run` and `make test` do all set-up on a fresh machine.
BUILD ?= build
TYPE  ?= Release
JOBS  ?= $(shell nproc)

.PHONY: all deps configure build test run bench clean
all: build

deps:
	@./scripts/deps.sh

$(BUILD)/CMakeCache.txt:
	@./scripts/deps.sh
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(TYPE) > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

configure: deps $(BUILD)/CMakeCache.txt

build: configure
	@cmake --build $(BUILD) -j $(JOBS) > $(BUILD)/build.log 2>&1 || (grep -E -B2 -A12 "error|Error" $(BUILD)/build.log | head -150; echo "frugal: build failed, full log in $(BUILD)/build.log"; exit 1)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

run: build
	@$(BUILD)/frugal study all --out results

bench: build
	@./scripts/bench.sh $(BUILD)

clean:
	rm -rf $(BUILD) $(BUILD).configure.log
