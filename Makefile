# Wraps CMake. Every target first installs any missing Debian packages (apt-get; sudo when not root).
BUILD ?= build
JOBS ?= $(shell nproc)
PACKAGES := cmake make g++ libsundials-dev libeigen3-dev libboost-program-options-dev \
            libboost-iostreams-dev libboost-filesystem-dev libboost-system-dev libgtest-dev \
            libgnuplot-iostream-dev gnuplot-nox
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps build test demo studies sanitize clean format

all: build

deps:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; \
	fi

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

demo: build
	$(BUILD)/bin/dem2d-study paper --output out/paper

studies: build
	$(BUILD)/bin/dem2d-study all

# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer, in its own build tree.
sanitize: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDEM2D_SANITIZE=ON
	cmake --build build-asan -j $(JOBS)
	cd build-asan && ctest --output-on-failure -j $(JOBS)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD) build-asan
