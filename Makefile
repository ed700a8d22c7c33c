# Orrery: two commands do everything on a fresh Debian machine.
#   make run   installs what is missing, builds, renders the paper's scenes to out/*.png
#   make test  the same, then every test (ctest)
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
ifdef CI
CMAKE_FLAGS += -DORRERY_WERROR=ON
endif

.PHONY: all deps configure build run test bench clean

all: build

deps:
	@bash tools/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

run: build
	@./$(BUILD)/apps/orrery/orrery render --out out

test: build
	@cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 600

bench: build
	@bash bench/run_all.sh $(BUILD)

clean:
	rm -rf $(BUILD) $(BUILD).configure.log out
