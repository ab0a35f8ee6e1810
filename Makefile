# The two commands of the README. Both set everything up first (tools/setup_env.sh is idempotent).
#   make run   the whole twin on the fp6 default: a bag and a comparison report against the paper in runs/fp6/
#   make test  ruff, mypy (strict on the core) and the whole pytest suite
.PHONY: run test setup

RUN_DIR ?= runs/fp6
DURATION ?= 20

setup:
	bash tools/setup_env.sh

run: setup
	bash tools/run_twin.sh $(RUN_DIR) $(DURATION)

test: setup
	bash tools/run_tests.sh
