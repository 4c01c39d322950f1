# simcov — the two commands are `make demo` and `make test`; everything else
# here is what they are made of.

BUILD_DIR ?= build
BUILD_TYPE ?= RelWithDebInfo
JOBS ?= $(shell nproc)
CTEST_ARGS ?=

.PHONY: all deps configure build test e2e demo bench fuzz format clean

all: build

deps:
	@scripts/deps.sh

$(BUILD_DIR)/build.ninja: | deps
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

configure: deps $(BUILD_DIR)/build.ninja

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -LE e2e_full $(CTEST_ARGS)

# Every end-to-end mission, the whole grid of variants and k included.
e2e: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -L e2e $(CTEST_ARGS)

demo: build
	scripts/demo.sh $(BUILD_DIR)

bench: build
	scripts/bench.sh $(BUILD_DIR)

fuzz: build
	scripts/fuzz.sh $(BUILD_DIR) $(or $(FUZZ_SECONDS),60)

format:
	@git ls-files '*.h' '*.cc' '*.proto' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
