# The two commands a newcomer runs: `make demo` and `make test`. Both set everything up first.
.PHONY: setup demo test lint bench

setup:
	@bash scripts/setup.sh

demo: setup
	.venv/bin/errandbot demo --auto

test: setup
	@bash scripts/ros-deps.sh
	.venv/bin/ruff check src tests benchmarks
	.venv/bin/mypy
	.venv/bin/python -m pytest -q

lint: setup
	.venv/bin/ruff check src tests benchmarks
	.venv/bin/mypy
