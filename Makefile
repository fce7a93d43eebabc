# heapdip: `make demo` and `make test` set up whatever is missing first.
PY      := .venv/bin/python
PYTEST  := $(PY) -m pytest
OUT     ?= runs/demo

.PHONY: setup test test-slow demo clean help

help:
	@echo "make setup      install Debian's yade + liggghts and create .venv/"
	@echo "make test       set up, then run the tests (engine tests included, slow ones not)"
	@echo "make test-slow  set up, then run the slow tests too"
	@echo "make demo       set up, then build a small heap and show its pressure profile"

setup:
	@bash tools/setup.sh

test: setup
	$(PYTEST) -m "not slow"

test-slow: setup
	$(PYTEST)

demo: setup
	@bash tools/demo.sh "$(OUT)"

clean:
	rm -rf runs/demo .pytest_cache
