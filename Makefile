# Emphasis Studio. Quick start on a fresh machine: `make run`, `make test`.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# Blender as a Python module (bpy 5.0.1, a cp311 wheel of ~370 MB pinning numpy 1.26) in its own
# venv, for the add-on's tests (tests/blender, run by make test); the project venv never gets it.
BLENDER_VENV := .venv-blender
BLENDER_PYTHON ?= python3.11
BLENDER_STAMP := $(BLENDER_VENV)/.installed
# Debian packages Qt's xcb platform and the Xvfb-based GUI tests need beyond a
# stock image (Mesa's llvmpipe, libEGL and most xcb libraries are already there).
SYSTEM_PACKAGES := xvfb xauth libxcb-icccm4 libxcb-keysyms1 libxcb-xinerama0 libxcb-cursor0 \
	libxkbcommon-x11-0 libxcb-image0 libxcb-render-util0 libxcb-shape0 libxcb-randr0 \
	libegl1 libgl1 libfontconfig1 libdbus-1-3

.PHONY: run test gltf-validator test-blender blender-addon wheel-check lint bench quality fuzz screenshot figures system-deps venv clean demos

$(STAMP): pyproject.toml setup.py
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

venv: $(STAMP)

system-deps:
	@missing=""; for p in $(SYSTEM_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -z "$$missing" ]; then exit 0; fi; \
	if [ "$$(id -u)" = 0 ]; then \
	  echo "installing Debian packages:$$missing"; \
	  (apt-get update -qq || true) && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing >/dev/null; \
	else \
	  echo "GUI tests need Debian packages; run: sudo apt-get install -y$$missing"; \
	fi

run: $(STAMP)
	@$(VENV)/bin/emphasis studio

test: system-deps $(STAMP) $(BLENDER_STAMP) gltf-validator
	$(VENV)/bin/lint-imports --no-cache
	$(PY) -m pytest
	$(MAKE) --no-print-directory test-blender
	@$(MAKE) --no-print-directory wheel-check

# The Khronos glTF validator (npm gltf-validator), which the glTF tests run on every export, in a
# git-ignored folder of the project; only when npm exists (the tests skip, saying why, without it).
GLTF_VALIDATOR_PREFIX := build/node
gltf-validator:
	@if ! command -v npm >/dev/null 2>&1; then echo "npm is not installed: the glTF validator tests will skip"; \
	elif [ ! -d $(GLTF_VALIDATOR_PREFIX)/node_modules/gltf-validator ]; then \
	  mkdir -p $(GLTF_VALIDATOR_PREFIX) && npm install --silent --prefix $(GLTF_VALIDATOR_PREFIX) gltf-validator \
	  || echo "could not install npm gltf-validator: the glTF validator tests will skip"; fi

$(BLENDER_STAMP): app/blender/requirements.txt
	@test -x $(BLENDER_VENV)/bin/python || $(BLENDER_PYTHON) -m venv $(BLENDER_VENV)
	$(BLENDER_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(BLENDER_VENV)/bin/python -m pip install --quiet -r app/blender/requirements.txt
	@touch $(BLENDER_STAMP)

test-blender: $(BLENDER_STAMP)
	$(BLENDER_VENV)/bin/python -m pytest -p no:cacheprovider tests/blender

# The installable add-on zip (Blender: Preferences > Add-ons > Install from Disk; docs/blender.md).
blender-addon: $(STAMP)
	$(PY) -m app.blender.build build/emphasis_studio_blender.zip

# The built wheel, installed in a clean venv outside the checkout, run from elsewhere (.ci/check_wheel).
wheel-check: system-deps $(STAMP)
	PY=$(PY) PYTHON=$(PYTHON) .ci/check_wheel

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy engine app
	$(VENV)/bin/lint-imports --no-cache

BENCH_STAMP := $(VENV)/.installed-bench
$(BENCH_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e '.[dev,bench]'
	@touch $(BENCH_STAMP)

bench: system-deps $(BENCH_STAMP)
	$(PY) -m benchmarks.run

# Capture quality figures (issues 9 and 19) on every motion file in ../shared/data, and in
# CORPUS (a folder: `make quality CORPUS=~/captures`); also part of make bench.
quality: $(STAMP)
	$(PY) -m benchmarks.run quality_capture $(if $(CORPUS),--corpus $(CORPUS))

# Issue 11's fuzz campaign: >= 10,000 mutated JSON and BVH inputs through every reading command,
# issue 24's: 600 mutated glTF/GLB files and file-reference tricks, 30 SIGKILLed batches;
# >= 100 writers killed over existing outputs; counts in docs/benchmarks.md (a slice runs in make test).
fuzz: system-deps $(STAMP)
	$(PY) -m benchmarks.run fuzz_campaign fuzz_gltf batch_kills

screenshot: system-deps $(STAMP)
	xvfb-run -a -s "-screen 0 1600x1000x24" $(PY) -m app.screenshot docs/studio.png

CMU_BVH := ../shared/data/cmu-01_01.bvh
figures: $(STAMP)
	$(PY) -m app.cli.main figures docs/figures
	@if [ -f $(CMU_BVH) ]; then \
	  $(PY) -m app.render.capture_figure $(CMU_BVH) --object RightArm --axis z --frames 150:1300 \
	    -o docs/figures/capture_rightarm_z.png && \
	  $(PY) -m app.render.capture_figure $(CMU_BVH) --object LeftUpLeg --axis x --frames 150:1300 \
	    -o docs/figures/capture_leftupleg_x.png; \
	else echo "$(CMU_BVH) absent: the capture figures of docs/bvh.md are not redrawn"; fi

demos: $(STAMP)
	$(PY) resources/make_demos.py

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache .hypothesis .import_linter_cache
