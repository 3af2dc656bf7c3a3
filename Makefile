# flexsym: `make demo` and `make test` do all the set-up on a fresh machine.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed

.PHONY: demo test test-slow generate check bench clean venv arm-toolchain mutate docs

venv: $(STAMP)

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[test]"
	touch $(STAMP)

generate: $(STAMP)
	$(BIN)/flexsym generate

check: $(STAMP)
	$(BIN)/flexsym generate --check

demo: $(STAMP)
	$(BIN)/flexsym generate
	mkdir -p report
	$(BIN)/flexsym report hub_beam --out report/hub_beam
	$(BIN)/flexsym report rotor_shaft_hub_beam --out report/rotor_shaft_hub_beam
	$(BIN)/flexsym report spinup_beam --out report/spinup_beam
	$(BIN)/flexsym report constrained_arm --out report/constrained_arm
	@echo "reports written to report/hub_beam/, report/rotor_shaft_hub_beam/, report/spinup_beam/ and report/constrained_arm/"

# Cortex-M4F cross compiler used by tests/test_export_c.py (Debian/Ubuntu, needs root)
arm-toolchain:
	command -v arm-none-eabi-gcc >/dev/null || (apt-get update && apt-get install -y gcc-arm-none-eabi)

test: $(STAMP)
	$(BIN)/python -m pytest -m "not slow" -q -n 2 --dist loadfile

# documentation site: build/docs/html (Sphinx -W; the tutorials run while it builds)
docs: $(STAMP)
	$(BIN)/pip install --quiet -e ".[docs]"
	$(BIN)/flexsym docs --out build/docs

test-slow: $(STAMP)
	$(BIN)/python -m pytest -m slow -q

# one-line plausible bugs, each must be killed by the suite (a few minutes; not part of test)
mutate: $(STAMP)
	$(BIN)/python tests/mutate/run.py

bench: $(STAMP)
	$(BIN)/python tests/bench/bench_eig.py
	$(BIN)/python tests/bench/bench_sim.py
	$(BIN)/python tests/bench/bench_generate.py
	$(BIN)/python tests/bench/bench_sweep.py --engines
	$(BIN)/python tests/bench/bench_linear_sim.py
	$(BIN)/python tests/bench/bench_motion.py --quick
	$(BIN)/python tests/bench/bench_tune.py
	$(BIN)/python tests/bench/bench_controller_c.py

clean:
	rm -rf $(VENV) report build .pytest_cache
