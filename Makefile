# The two commands a newcomer runs: `make demo` and `make test`. Both set everything up first.
# `make check` is the quick loop while changing code: lint, types and the tests that need none of
# the heavy real parts (the markers in pyproject.toml; tests/conftest.py gives them).
.PHONY: setup demo test check lint bench

# The whole suite runs in one worker more than there are cores (up to four), a test file to a
# worker: a file's module fixtures (a ROS master, a browser, the model) start once, and most tests
# spend part of their time waiting on the processes they start (errandbot, PostgreSQL, a ROS
# graph, Chromium) or on a simulated robot's steps, time the extra worker fills. On 2 cores, one
# worker per core left a quarter of the CPU idle: 13 min 4 s against 10 min 57 s with three.
# Files start longest first (tests/conftest.py orders them; --no-loadscope-reorder keeps that
# order instead of xdist's, by number of tests, which started the slowest files last): three
# fresh-clone runs then took 10 min 2 s, 9 min 51 s and 10 min 43 s, against a median of 12 min 5 s.
WORKERS = -n $(shell .venv/bin/python -c "import os; print(min(4, (os.cpu_count() or 1) + 1))" 2>/dev/null || echo 2) --dist loadfile --no-loadscope-reorder

# mypy keeps its incremental cache in the user's cache directory, so a fresh clone checks again
# only the modules that differ from the last checkout checked (15 s of CPU otherwise).
MYPY = MYPY_CACHE_DIR="$${XDG_CACHE_HOME:-$$HOME/.cache}/errandbot/mypy" .venv/bin/mypy

# The package compiled once before the tests: where PYTHONDONTWRITEBYTECODE is set, each of the
# suite's hundreds of errandbot processes would otherwise compile it again (a tenth of a second).
COMPILE = .venv/bin/python -m compileall -q -j 0 src

FAST = not model and not ocr and not postgres and not ros and not ros2 and not browser and not eus and not slow

setup:
	@bash scripts/setup.sh

demo:
	@bash scripts/setup.sh demo
	.venv/bin/errandbot demo --auto

test: setup
	@bash scripts/ros-deps.sh
	@bash scripts/ros2-deps.sh
	.venv/bin/ruff check src tests benchmarks
	$(MYPY)
	$(COMPILE)
	.venv/bin/python -m pytest -q $(WORKERS)

check:
	.venv/bin/ruff check src tests benchmarks
	$(MYPY)
	$(COMPILE)
	.venv/bin/python -m pytest -q -m "$(FAST)"

lint: setup
	.venv/bin/ruff check src tests benchmarks
	$(MYPY)
