# heapdip: `make demo` and `make test` set up whatever is missing first.
PY      := .venv/bin/python
PYTEST  := $(PY) -m pytest
OUT     ?= runs/demo
N       ?= 30
NP      ?= 1
WORKERS ?= 2
# the paper study (docs/investigations/paper-study.md): CONFIG=wedge-4x5 (a [[config]] of
# sweeps/paper.toml) runs one
ONLY     = $(if $(CONFIG),--only $(CONFIG))
# yade-heap and liggghts-heap write to OUT when it is given, else to runs/yade-N, runs/lig-N
YADE_OUT = $(if $(filter command line environment,$(origin OUT)),$(OUT),runs/yade-$(N))
LIG_OUT  = $(if $(filter command line environment,$(origin OUT)),$(OUT),runs/lig-$(N))

.PHONY: setup test test-slow demo yade-heap liggghts-heap bench clean help \
        paper paper-refsolver paper-liggghts paper-yade paper-study

help:
	@echo "make setup      install Debian's yade + liggghts and create .venv/"
	@echo "make test       set up, then run the tests (engine tests included, slow ones not)"
	@echo "make test-slow  set up, then run the slow tests too"
	@echo "make demo       set up, then build a small heap and show its pressure profile"
	@echo "make yade-heap N=30 OUT=runs/yade-30 [ARGS='--seed 2']   a YADE heap of N prisms"
	@echo "make liggghts-heap N=300 OUT=runs/lig-300 [NP=2] [VARS='-var mu_roll 0']   a LIGGGHTS sphere heap"
	@echo "make bench [BENCH_ARGS='--n 200 1000']   the three engines' cost per particle-step -> docs/performance.md"
	@echo "make paper-refsolver [CONFIG=wedge-4x5] [WORKERS=2]   the paper's heaps x 5 seeds, 2-h resumable chunks"
	@echo "make paper-liggghts | paper-yade | paper-study   the sphere baseline, the YADE cross-check, the tables"
	@echo "make paper      all of the paper study, resumable (hours to days on 2 cores; docs/investigations/paper-study.md)"

setup:
	@bash tools/setup.sh

# the tests on every core (pytest-xdist, a file per worker), then the two-thread tests alone:
# they need two idle cores
JOBS    ?= $(shell nproc)
test: setup
	$(PYTEST) -m "not slow and not two_threads" -n $(JOBS) --dist loadfile
	$(PYTEST) -m "two_threads and not slow"

test-slow: setup
	$(PYTEST) -m "not two_threads and not slow" -n $(JOBS) --dist loadfile
	$(PYTEST) -m "two_threads or slow"

demo: setup
	@bash tools/demo.sh "$(OUT)"

yade-heap: setup
	tools/yade-repeatable -n -x yade_scripts/heap.py --n $(N) --out $(YADE_OUT) $(ARGS)

liggghts-heap: setup
	@bash tools/liggghts_heap.sh $(N) $(LIG_OUT) $(NP) $(VARS)

bench: setup
	$(PY) bench/engines.py $(BENCH_ARGS)

paper-refsolver: setup
	tools/sweep_chunks.sh sweeps/paper.toml 100 2 -- --workers $(WORKERS) $(ONLY)

paper-liggghts: setup
	$(PY) -m heapcore sweep sweeps/paper-liggghts.toml --workers $(WORKERS)

paper-yade: setup
	$(PY) -m heapcore sweep sweeps/yade-crosscheck.toml --workers $(WORKERS)

paper-study: setup
	@mkdir -p runs/paper runs/paper-small  # a new machine has none: the committed heaps are carried
	$(PY) -m postprocess study runs/paper --out docs/data/paper --img docs/img/paper --doc docs/investigations/paper-study.md
	$(PY) -m postprocess study runs/paper-small --min-per-bin 3 --out docs/data/paper-small \
	    --img docs/img/paper-small --doc docs/investigations/paper-study.md

paper: paper-liggghts paper-refsolver paper-yade paper-study

clean:
	rm -rf runs/demo .pytest_cache
