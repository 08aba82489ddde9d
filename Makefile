# porosph: the two commands of the README are `make run` and `make test`.
# Every target installs missing Debian packages first (scripts/install-deps.sh, idempotent).

BUILD ?= build
JOBS ?= $(shell nproc)
PYTHON := /usr/bin/python3
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: all deps configure build run test validate bench test-asan clean paper

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > /dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The default case: the dam break at low resolution, ParaView output and a plot of the front
# against the experiments, in output/dambreak.
run: build
	$(BUILD)/bin/porosph run cases/dambreak.yaml --overwrite
	$(PYTHON) tools/plot_dambreak.py output/dambreak
	@echo "ParaView: open output/dambreak/particles.pvd and output/dambreak/walls.vtp"

# The whole test suite (unit, physics and tool tests).
test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600

# Longer validation runs with plots and error tables in validation-results/.
validate: build
	$(PYTHON) tools/validate.py --porosph $(BUILD)/bin/porosph

# The paper's whole study (tools/paper.py): every case of the paper into output/paper/, its
# figures and tables, output/paper/summary.md. Hours at the paper's resolutions;
# PAPER_END_TIME=T cuts every run to T s simulated (a smoke check of the pipeline).
# PAPER_JOBS=N runs N cases at once (default one per core, each on one thread).
PAPER_END_TIME ?=
PAPER_JOBS ?=
paper: build
	$(PYTHON) tools/paper.py --porosph $(BUILD)/bin/porosph $(if $(PAPER_END_TIME),--end-time $(PAPER_END_TIME),) $(if $(PAPER_JOBS),--jobs $(PAPER_JOBS),)

bench: deps
	@cmake -S . -B $(BUILD)-bench -DCMAKE_BUILD_TYPE=Release -DPOROSPH_BUILD_BENCH=ON > /dev/null
	@cmake --build $(BUILD)-bench -j $(JOBS) --target porosph_bench
	$(BUILD)-bench/bench/porosph_bench --benchmark_out=bench/results.csv --benchmark_out_format=csv
	$(PYTHON) tools/plot_bench.py bench/results.csv --out docs/figures

# Unit tests under AddressSanitizer and UndefinedBehaviorSanitizer.
test-asan: deps
	@cmake -S . -B $(BUILD)-asan -DCMAKE_BUILD_TYPE=Debug -DPOROSPH_SANITIZE=ON > /dev/null
	@cmake --build $(BUILD)-asan -j $(JOBS)
	cd $(BUILD)-asan && ctest --output-on-failure -L unit -j $(JOBS)

clean:
	rm -rf $(BUILD) $(BUILD)-bench $(BUILD)-asan

# libFuzzer on the case-file loader under ASan + UBSan (clang from Debian, installed by
# scripts/install-deps.sh --fuzz; not part of `make test`). New inputs go to $(BUILD)-fuzz/corpus,
# seeds are read from tests/fuzz/corpus; an input that crashes, leaks, hangs past 10 s or takes
# more than 2 GB stops the run with a non-zero exit and is kept in $(BUILD)-fuzz/artifacts/
# (add it to tests/fuzz/corpus, which `make test` replays). FUZZ_TIME seconds (default 600;
# .ci/run uses 60).
FUZZ_TIME ?= 600
FUZZ_FLAGS = -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix=$(BUILD)-fuzz/artifacts/
.PHONY: fuzz
fuzz:
	@bash scripts/install-deps.sh --fuzz
	@cmake -S . -B $(BUILD)-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DPOROSPH_BUILD_FUZZ=ON -DPOROSPH_BUILD_TESTS=OFF -DPOROSPH_WERROR=OFF > /dev/null
	@cmake --build $(BUILD)-fuzz -j $(JOBS) --target fuzz_case_loader
	@mkdir -p $(BUILD)-fuzz/corpus $(BUILD)-fuzz/artifacts
	$(BUILD)-fuzz/tests/fuzz/fuzz_case_loader -max_total_time=$(FUZZ_TIME) $(FUZZ_FLAGS) \
	  $(BUILD)-fuzz/corpus tests/fuzz/corpus
