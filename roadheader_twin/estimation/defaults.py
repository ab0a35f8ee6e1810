"""Defaults shared by the estimate command, the offline estimator and the node (light: no numba, no scipy, so
that `roadheader-twin --help` and the command's parser stay quick)."""

from __future__ import annotations

DEFAULT_CHANNELS = ("shell.ax", "shell.ay")
NOISE_FRACTION = 0.02  # measurement noise std assumed per channel, as a fraction of its RMS (X-K7)
