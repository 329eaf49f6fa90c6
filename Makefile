# Two set-up commands: `make demo` and `make test`. Both install what they need, and are
# quick on a second run (each install step leaves a stamp that the next run reuses).

PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

FREECAD_LIB := /usr/lib/freecad-python3/lib
CONVERT_STAMP := $(VENV)/.freecad-linked

.PHONY: demo test lint typecheck openmc-env convert-env bench clean web browser kicad real-parts real-corpus

$(STAMP): pyproject.toml
	@$(PYTHON) -c "import ensurepip, venv" 2>/dev/null || (apt-get update -q && apt-get install -y -q python3-venv)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q torch==2.13.0  # the CPU wheel; an unpinned torch pulls a CUDA build
	$(BIN)/pip install -q -e '.[dev,cad,convert,dataset,synth,ray,train,complete,serve]'
	touch $@

# FreeCAD (for GEOUNED) comes from Debian and imports from Python 3.11; the venv sees it through a .pth file.
$(CONVERT_STAMP): $(STAMP)
	@test -d $(FREECAD_LIB) || (apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q freecad-python3)
	printf '$(FREECAD_LIB)\n/usr/share/freecad/Mod/Part\n' > "$$($(BIN)/python -c 'import site; print(site.getsitepackages()[0])')/freecad.pth"
	$(BIN)/python -c "import FreeCAD, geouned" && touch $@

convert-env: $(CONVERT_STAMP)

# KiCad's 3D models (Debian's kicad-packages3d, 6.0.10: CC-BY-SA 4.0 with the KiCad library exception), a
# real-part source for `csgpt convert`; not needed by `make test`. The .deb is 379 MB; its VRML copies of the
# models (about 5 GB unpacked) are left out, only the STEP files are installed, under $(KICAD_MODELS).
KICAD_MODELS := /usr/share/kicad/3dmodels
KICAD_STAMP := build/.kicad-installed

$(KICAD_STAMP):
	@ls $(KICAD_MODELS)/*/*.step >/dev/null 2>&1 || (apt-get update -q && DEBIAN_FRONTEND=noninteractive \
		apt-get install -y -q --no-install-recommends -o DPkg::Options::=--path-exclude='$(KICAD_MODELS)/*.wrl' \
		-o DPkg::Options::=--path-exclude='$(KICAD_MODELS)/*/*.wrl' kicad-packages3d)
	@mkdir -p $(@D) && echo "$$(find $(KICAD_MODELS) -iname '*.step' -o -iname '*.stp' | wc -l) STEP files in $(KICAD_MODELS)"
	touch $@

kicad: $(KICAD_STAMP)

# The real-part source folders (MFCAD and ABC from ../shared/data, KiCad's models), one per source, under
# build/real-parts/; resumable (see scripts/build_real_parts.py).
real-parts: $(CONVERT_STAMP) $(KICAD_STAMP)
	$(BIN)/python scripts/build_real_parts.py

# The real corpus: the three real sources' parts, large ones as sub-parts of 2..10 cells, as training pairs.
SUBPARTS ?= 8
real-corpus: real-parts
	$(BIN)/csgpt dataset mfcad=build/real-parts/mfcad abc=build/real-parts/abc-large kicad=build/real-parts/kicad \
		-o build/real-corpus --subparts $(SUBPARTS) --workers 2

openmc-env:
	bash scripts/make-openmc-env.sh

# A part the project makes, through the CAD kernel and GEOUNED and back; then the shipped model completes a partial part.
demo: $(CONVERT_STAMP)
	@mkdir -p demo-out
	$(BIN)/csgpt example manifold -o demo-out/manifold.py
	$(BIN)/csgpt export demo-out/manifold.py -o demo-out/manifold.step
	$(BIN)/csgpt convert demo-out/manifold.step -o demo-out/parts --no-progress
	$(BIN)/csgpt check demo-out/parts/manifold-*.py
	$(BIN)/csgpt render demo-out/manifold.py -o demo-out/manifold.png
	$(BIN)/csgpt complete examples/stud_plate_base.py -o demo-out/stud_plate --seed 1

# The page of `csgpt serve`: three.js and esbuild from the npm registry (pinned in web/package-lock.json),
# bundled into src/csgpt/serve/static/ (git-ignored); esbuild's own binary comes as a package, so no install scripts run.
WEB_STAMP := web/node_modules/.installed
PAGE := src/csgpt/serve/static/index.html

$(WEB_STAMP): web/package.json web/package-lock.json
	cd web && npm ci --ignore-scripts --no-audit --no-fund
	touch $@

$(PAGE): $(WEB_STAMP) web/build.mjs web/index.html $(wildcard web/src/*)
	cd web && npm run --silent build

web: $(PAGE)

# The browser tests drive Debian's Chromium (Playwright's own download does not work here).
browser:
	@test -x /usr/bin/chromium || (apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium)

lint: $(STAMP)
	$(BIN)/ruff check src tests bench
	$(BIN)/ruff format --check src tests bench

typecheck: $(STAMP)
	$(BIN)/mypy

test: $(STAMP) $(CONVERT_STAMP) openmc-env lint typecheck web browser
	$(BIN)/python -m pytest -q

bench: $(CONVERT_STAMP)
	$(BIN)/python bench/check_speed.py
	$(BIN)/python bench/convert_speed.py
	$(BIN)/python bench/render_speed.py

clean:
	rm -rf $(VENV) .venv-openmc demo-out .pytest_cache .mypy_cache .ruff_cache

# The paper's Table 1 ablation: four tiny models (none, cut, order, cut & order) on one test split.
# PARTS is a `csgpt convert` folder, e.g. from `csgpt synth -n 4000 -o steps && csgpt build steps -o data`.
PARTS ?= data/parts
ABLATION_STEPS ?= 800
ABLATION_PAIRS ?= 200
ABLATION_CANDIDATES ?= 8
ablation: $(STAMP)
	$(BIN)/python -m csgpt.evaluate.ablation $(PARTS) -o ablation --steps $(ABLATION_STEPS) --limit $(ABLATION_PAIRS) \
		--num-candidates $(ABLATION_CANDIDATES)
