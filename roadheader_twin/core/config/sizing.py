"""What a finite run of a configuration draws at once, in bytes: the random pick-load factors (A-N4, A-N5).

Arithmetic on the configuration only, so that `roadheader-twin up` checks the load generator's memory before
it starts anything without importing the model (numba and the kernels' modules: ~1 s of CPU in the command's
own process before the nodes start); core.simulate uses it for a whole run's estimate.
"""

from __future__ import annotations

from roadheader_twin.core.config.schema import TwinConfig

FACTOR_BYTES = 16  # per pick and load sample: the z and y factors (float32) and their float64 intermediates


def factor_bytes(config: TwinConfig, duration: float) -> float:
    """Bytes of the random pick-load factors a finite run of warm-up + `duration` s draws at once (A-N4, A-N5):
    what the load generator holds, offline and in the load_generator node."""
    total = config.integrator.warmup + duration
    return total / config.load.dt * config.head.lines * config.head.helices * FACTOR_BYTES
