"""Relations between configuration values that a range cannot express (checked before anything runs)."""

from __future__ import annotations

from roadheader_twin.core.config.resolved_channels import sensor_channels
from roadheader_twin.core.config.schema import POINTS_SECTION, BearingConfig, LoadConfig, SensorConfig, TwinConfig
from roadheader_twin.errors import ConfigError

MIN_DT = 1e-9  # s, the smallest integrator.dt (A-N1) a run accepts
MIN_CUTOFF_HZ = 1.0  # Hz, the lowest anti-alias corner of the virtual accelerometer
MIN_IMPACT_RATE_HZ = 1e-6  # Hz, the lowest non-zero impact rate (a smaller one overflows the thinning, S-I5)


def output_period(config: TwinConfig) -> float:
    """Interval of the recorded rotor states in s: integrator.dt * output_every (A-N7; 100 us = 10 kHz)."""
    return config.integrator.dt * config.integrator.output_every


def check_consistency(config: TwinConfig) -> None:
    """Relations between values that a range cannot express (checked before anything runs)."""
    load, integ, head, sensor = config.load, config.integrator, config.head, config.sensor
    if integ.dt < MIN_DT:  # 4/dt^2 of the Newmark coefficients overflows long before dt reaches 0
        raise ConfigError(f"integrator.dt = {integ.dt:g} s is below {MIN_DT:g} s ({1 / MIN_DT:g} steps per "
                          "simulated second; the model's highest modes need ~1e5)")
    ratio = load.dt / integ.dt
    if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
        raise ConfigError(
            f"integrator.dt = {integ.dt:g} s must divide load.dt = {load.dt:g} s a whole number of times"
        )
    if config.hf_path.enabled and integ.step_control != "fixed":  # S-HF4: the step is the housings' business
        raise ConfigError(
            f"integrator.step_control = {integ.step_control}: resolves only the modes below integrator."
            "control_band_hz; with hf_path.enabled the kHz housings need a fixed integrator.dt (25 us: 1.9 % period "
            "error at 3 kHz, docs/model.md S-HF4)"
        )
    if head.engaged_to_deg <= head.engaged_from_deg:
        raise ConfigError(
            f"head.engaged_to_deg = {head.engaged_to_deg:g} must exceed head.engaged_from_deg = "
            f"{head.engaged_from_deg:g}"
        )
    if head.r_tip > head.r_max:
        raise ConfigError(f"head.r_tip = {head.r_tip:g} m must not exceed head.r_max = {head.r_max:g} m")
    for name in ("b1", "b2"):
        bearing: BearingConfig = getattr(config.bearings, name)
        if bearing.inner_radius >= bearing.outer_radius:
            raise ConfigError(
                f"bearings.{name}.inner_radius must be smaller than bearings.{name}.outer_radius"
            )
    _check_sensor(sensor, output_period(config))
    _check_impacts(load)
    _check_faults(config)
    if config.shell.boom.enabled and not config.shell.enabled:
        raise ConfigError("shell.boom.enabled = true needs shell.enabled = true (the boom's modes carry the shell)")
    if (config.shell.boom.enabled and not (config.shell.boom.bend_x_hz or config.shell.boom.slew_hz)) \
            or (config.shell.boom.enabled and not (config.shell.boom.bend_y_hz or config.shell.boom.lift_hz)):
        raise ConfigError("shell.boom: each plane needs a mode (slew_hz or bend_x_hz, lift_hz or bend_y_hz > 0)")
    sensor_channels(config)  # units and directions of the points resolve (ConfigError otherwise)
    for point in config.sensor_points:
        if point.body == "shell" and point.offset > config.shell.length:
            raise ConfigError(f"{POINTS_SECTION}.{point.name}.offset = {point.offset:g} m lies beyond the arm: "
                              f"shell.length = {config.shell.length:g} m")


def _check_impacts(load: LoadConfig) -> None:
    """An impact pulse must span at least two load samples, or the load grid cannot carry it (S-I4)."""
    impacts = load.impacts
    if impacts.enabled and 0.0 < impacts.rate_hz < MIN_IMPACT_RATE_HZ:
        raise ConfigError(f"load.impacts.rate_hz = {impacts.rate_hz:g} Hz: 0 (none) or at least "
                          f"{MIN_IMPACT_RATE_HZ:g} Hz (one impact in ~12 days of cutting, S-I5)")
    if impacts.enabled and impacts.duration_s < 2.0 * load.dt:
        raise ConfigError(
            f"load.impacts.duration_s = {impacts.duration_s:g} s must be at least 2 * load.dt = {2.0 * load.dt:g} s "
            "(the pulse is sampled on the load grid, S-I4)"
        )


def _check_faults(config: TwinConfig) -> None:
    """Fault values that depend on the rest of the configuration (docs/faults.md)."""
    n_picks = config.head.lines * config.head.helices
    bad = [p for p in config.faults.lost_picks.picks if p >= n_picks]
    if bad:
        raise ConfigError(
            f"faults.lost_picks.picks = {list(config.faults.lost_picks.picks)}: pick {bad[0]} does not exist "
            f"(head.lines * head.helices = {n_picks} picks, numbered 0 to {n_picks - 1})"
        )
    eps = config.rotor.eps_gc + config.faults.spline_wear.eps_gc
    if eps >= 1.0:
        raise ConfigError(
            f"rotor.eps_gc + faults.spline_wear.eps_gc = {eps:g} must stay below 1 (k_gc(t) > 0, A-S2)"
        )


def _check_sensor(sensor: SensorConfig, period: float) -> None:
    """The virtual accelerometer samples the recorded states (rate 1/period) after an anti-alias low-pass."""
    rate = 1.0 / period
    where = f"integrator.dt * integrator.output_every = {period:g} s, i.e. {rate:g} Hz"
    if sensor.sample_rate > rate * (1 + 1e-12):
        raise ConfigError(
            f"sensor.sample_rate = {sensor.sample_rate:g} Hz exceeds the rotor output rate ({where})"
        )
    cutoff = sensor.cutoff_ratio * sensor.sample_rate
    if cutoff < MIN_CUTOFF_HZ:  # the 8th-order Butterworth design turns singular for corners near 0
        raise ConfigError(f"sensor.cutoff_ratio * sensor.sample_rate = {cutoff:g} Hz: the anti-alias corner must be "
                          f"at least {MIN_CUTOFF_HZ:g} Hz")
    if cutoff >= rate / 2.0:
        raise ConfigError(
            f"sensor.cutoff_ratio * sensor.sample_rate = {cutoff:g} Hz must lie below the Nyquist frequency "
            f"{rate / 2.0:g} Hz of the rotor output ({where})"
        )
    if sensor.imu_rate > sensor.sample_rate:
        raise ConfigError(
            f"sensor.imu_rate = {sensor.imu_rate:g} Hz exceeds sensor.sample_rate = {sensor.sample_rate:g} Hz"
        )
