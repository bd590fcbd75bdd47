# TrainTrack: build, package and test the FMI 2.0 Co-Simulation FMU. See docs/fmu.md.
VENV := .venv
PYTHON := $(VENV)/bin/python
FMU := target/fmu/TrainTrack.fmu

.PHONY: fmu test rust-test fmu-test run sweep bench readme clean-venv

fmu:
	cargo build --release --lib --bins
	target/release/package_fmu target/release/libtraintrack.so $(FMU)

test: rust-test fmu fmu-test

rust-test:
	cargo test --release

# The venv is rebuilt when the pinned requirements change.
$(VENV)/.installed: fmu-tests/requirements.txt
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -r fmu-tests/requirements.txt
	touch $@

fmu-test: fmu $(VENV)/.installed
	$(PYTHON) -m pytest -q fmu-tests

run: fmu $(VENV)/.installed
	$(PYTHON) study/paper_study.py --fmu $(FMU) --out out
	$(PYTHON) study/liftoff.py --fmu $(FMU) --out out
	$(PYTHON) tools/publish_readme.py findings --out out
	$(PYTHON) tools/publish_readme.py liftoff --out out

# A parameter study on Dask (docs/sweep.md): make sweep [STUDY=studies/paper.toml] [WORKERS=2]
STUDY := studies/sensitivity.toml
sweep: fmu $(VENV)/.installed
	$(PYTHON) -m traintrack_sweep $(STUDY) $(if $(WORKERS),--workers $(WORKERS))

bench: fmu $(VENV)/.installed
	cargo bench --bench performance | tee target/bench.md
	$(PYTHON) benches/fmu_throughput.py --fmu $(FMU) | tee -a target/bench.md
	$(PYTHON) tools/publish_readme.py bench --table target/bench.md

# README.md's variable table (between its markers) from modelDescription/variables.json.
readme:
	cargo run --release --quiet --bin variables_table -- --readme README.md

clean-venv:
	rm -rf $(VENV)
