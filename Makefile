# gaitopt: the two commands the README promises, and the rest of the experiments.
# Everything builds with cargo from crates.io; nothing else is installed.

CARGO ?= cargo
## The cargo profile of `build` and `wheel`: `release` for the experiments. `make test` builds
## with `release-tests` (Cargo.toml: the same numbers, a shorter build for its many binaries).
PROFILE ?= release
TEST_PROFILE := release-tests
GAIT = target/$(PROFILE)/gait

.PHONY: optimal-gait parameter-study thesis fit calibrate test python-test python-env wheel cluster-test fuzz bench thesis-example periodic-step build

build:
	$(CARGO) build --profile $(PROFILE) --locked --bin gait

## The main job: the optimal gait from 0.6 to 2.0 m/s, compared with observed cadence. Its
## fitted and calibrated variants read the committed results/fit/fit.json and
## results/calibration/*/kuo.json (remake them with `make fit` and `make calibrate`).
optimal-gait: build
	$(GAIT) sweep experiments/optimal-gait.json --out results/optimal-gait
	@echo "plots: results/optimal-gait/*.svg (open in a browser); summary: results/optimal-gait/summary.json"

## Optimal cadence at 1.3 m/s over k_shank x knee friction (results/parameter-study/study.svg).
parameter-study: build
	$(GAIT) sweep experiments/parameter-study.json --out results/parameter-study
	@echo "plot: results/parameter-study/study.svg"

## The thesis's tables and figures with REPORT.md (results/thesis/).
thesis: build
	$(GAIT) thesis --out results/thesis

## k_thigh, k_shank, b, c fitted to Winter's measured swing (results/fit/).
fit: build
	$(GAIT) fit experiments/fit-winter.json --out results/fit

## Kuo's swing-cost coefficient calibrated on the WBDS young adults' cadence, with fixed-fraction
## and hip-travel timing and with the periodic step, its push-off after heel strike and split;
## then the hip spring's cost coefficient, with the split periodic step and with hip-travel
## timing (results/calibration/*/).
calibrate: build
	$(GAIT) calibrate experiments/calibrate-kuo-fixed-fraction.json --out results/calibration/fixed-fraction
	$(GAIT) calibrate experiments/calibrate-kuo-hip-travel.json --out results/calibration/hip-travel
	$(GAIT) calibrate experiments/calibrate-kuo-periodic.json --out results/calibration/periodic
	$(GAIT) calibrate experiments/calibrate-kuo-split.json --out results/calibration/split
	$(GAIT) calibrate experiments/calibrate-hip-spring-split.json --out results/calibration/split-hip-spring
	$(GAIT) calibrate experiments/calibrate-hip-spring-hip-travel.json --out results/calibration/hip-travel-hip-spring

## Every test of the Rust crates (optimised build: the sweep tests run real optimisations), then
## the Python package's. The property tests draw their cases from a fixed seed here, so that a
## run is reproducible; `make fuzz` draws new ones every time.
test:
	PROPTEST_RNG_SEED=20261216 $(CARGO) test --profile $(TEST_PROFILE) --locked
	$(MAKE) -j2 python-test PROFILE=$(TEST_PROFILE)

## The Python wheel: abi3 (any CPython >= 3.9), in target/wheels/, with the example run files
## and the data they link to inside the package; it installs with pip where there is no Rust.
## maturin comes from PyPI into a build environment under target/.
BUILD_VENV := target/maturin-venv
wheel:
	python3 -m venv $(BUILD_VENV)
	$(BUILD_VENV)/bin/pip install -q --upgrade pip 'maturin>=1.9,<2'
	bash python/bundle.sh
	rm -f target/wheels/gaitopt-*.whl
	cd python && CARGO_TARGET_DIR="$(CURDIR)/target" ../$(BUILD_VENV)/bin/maturin build --profile $(PROFILE) --locked --quiet --out ../target/wheels
	@ls target/wheels/gaitopt-*.whl

## The Python package: the wheel installed into a fresh virtual environment (numpy, pandas,
## pytest from PyPI) with no cargo or rustc on PATH, one optimisation run from outside the
## repository, then the tests against the CLI.
VENV := target/python-venv
NO_RUST_PATH := $(CURDIR)/$(VENV)/bin:/usr/bin:/bin
python-test: build wheel python-env
	env PATH="$(NO_RUST_PATH)" sh -c '! command -v cargo && ! command -v rustc && pip install -q target/wheels/gaitopt-*.whl'
	cd /tmp && env PATH="$(NO_RUST_PATH)" python -c "import gaitopt; r = gaitopt.optimize(gaitopt.example('optimal-gait.json'), speed=1.3, variant='improved.thesis+kuo.fixed-fraction'); assert r['status'] == 'optimal', r['status']; print('installed wheel:', gaitopt.__file__, round(r['cadence_steps_min'], 1), 'steps/min')"
	GAIT_BIN="$(CURDIR)/$(GAIT)" $(VENV)/bin/pytest -q python/tests

## The Python tests' fresh virtual environment (numpy, pandas, pytest from PyPI): a prerequisite of
## `python-test` that needs no build, so `make -j2` fetches it while the wheel compiles.
python-env:
	rm -rf $(VENV)
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip numpy pandas pytest

## The job array on a real SLURM scheduler: a throwaway one-node cluster (as root; installs
## slurm-wlm and munge if missing) runs experiments/slurm/sweep-array.sh over the parameter study
## and the canonical sweep, cancels and resubmits one task, and checks each merged summary.json
## is byte-identical to the committed result.
cluster-test:
	bash experiments/slurm/cluster-test.sh

## The property tests and the run-file fuzzer with many more cases than `make test` runs
## (GAIT_CASES: 20000 run files x 4 generators, 2000 swings, 250 optimisations, 100 periodic ones),
## then the checks too long for `make test` (the six calibrations' whole searches run again, of
## which `make test` sweeps the trials either side of each chosen coefficient, and the whole
## canonical sweep with central differences, of whose 27 variants `make test` sweeps 7).
fuzz:
	GAIT_CASES=20000 $(CARGO) test --profile $(TEST_PROFILE) --locked --test runfile_fuzz
	GAIT_CASES=2000 $(CARGO) test --profile $(TEST_PROFILE) --locked --test properties --test periodic
	$(CARGO) test --profile $(TEST_PROFILE) --locked --test canonical -- --ignored

## Benchmarks (`crates/bench`): criterion's shooting solve of the thesis example and one optimisation at 1.3 m/s
## (exact and central differences), then old against new in one run (experiments/bench/sweeps.sh:
## one periodic point, timed and its instructions counted, the canonical sweep, its periodic
## variants alone and `make calibrate`, with this checkout's binary and one built from the commit
## before the speed work, each sweep twice, old-new-new-old: about 25 minutes on 2 cores;
## OLD=<commit> chooses another).
bench: build
	$(CARGO) bench --locked -p gait-bench
	experiments/bench/sweeps.sh $(GAIT)

## The thesis's Table 1-3 example.
thesis-example: build
	$(GAIT) shoot experiments/thesis-example.json

## One whole periodic step (swing, heel strike onto double support, double support).
periodic-step: build
	$(GAIT) shoot experiments/periodic-step.json
