# The two commands of the README. Both set everything up first (tools/setup_env.sh is idempotent).
#   make run   the whole twin of the measured machine (config/fp6_paper.yaml, the paper calibration): a bag and a
#              comparison report against the paper in runs/fp6_paper/ (CONDITION=fp6: the MODEL.md default)
#   make test  ruff, mypy (strict on the core) and the whole pytest suite
.PHONY: run test setup

CONDITION ?= fp6_paper
RUN_DIR ?= runs/$(CONDITION)
DURATION ?= 20

setup:
	bash tools/setup_env.sh

run: setup
	bash tools/run_twin.sh $(RUN_DIR) $(DURATION) $(CONDITION)

test: setup
	bash tools/run_tests.sh
