"""Order tracking on the head angle: a chirp with a known speed ramp keeps its orders (analytic)."""

from __future__ import annotations

import numpy as np
import pytest

from roadheader_twin.analysis.order_map import head_angle_rev, order_map

FS = 2048.0
F0, F1, RAMP_S = 55.0 / 60.0, 27.0 / 60.0, 20.0  # Hz: fp6 -> fp10 head speed, linear over 20 s


def analytic_angle(t: np.ndarray) -> np.ndarray:
    """Revolutions of a linear ramp F0 -> F1 over RAMP_S s: F0 t + (F1 - F0) t^2 / (2 RAMP_S)."""
    return F0 * t + (F1 - F0) * t * t / (2.0 * RAMP_S)


def test_head_angle_is_the_exact_integral_of_a_piecewise_linear_speed() -> None:
    speed_t = np.arange(0.0, RAMP_S + 1e-9, 1.0 / 16.0)
    t = np.linspace(0.0, RAMP_S, 5001)
    angle = head_angle_rev(t, speed_t, F0 + (F1 - F0) * speed_t / RAMP_S)
    assert np.max(np.abs(angle - analytic_angle(t))) < 1e-12
    assert head_angle_rev(np.array([-1.0, RAMP_S + 2.0]), speed_t, F0 + (F1 - F0) * speed_t / RAMP_S) == \
        pytest.approx([-F0, analytic_angle(np.array([RAMP_S]))[0] + 2.0 * F1])


def test_orders_stay_put_while_the_speed_ramps_from_55_to_27_rpm() -> None:
    """x = 2 sin(2 pi 3 theta) + 0.5 sin(2 pi 49 theta) + noise: in every segment the 3rd order holds 2.0 and
    the mesh order z = 49 holds 0.5 (1 %), both the largest lines, while their frequencies fall by half."""
    t = np.arange(round(RAMP_S * FS)) / FS
    theta = analytic_angle(t)
    rng = np.random.default_rng(3)
    x = 2.0 * np.sin(2 * np.pi * 3 * theta) + 0.5 * np.sin(2 * np.pi * 49 * theta) + 0.05 * rng.standard_normal(t.size)
    speed_t = np.arange(0.0, RAMP_S + 1e-9, 1.0 / 16.0)  # the tachometer: one speed per sensor block
    om = order_map(x, FS, 0.0, speed_t, F0 + (F1 - F0) * speed_t / RAMP_S, revs_per_segment=2)
    assert len(om.t_s) >= 8
    assert om.orders[1] - om.orders[0] == pytest.approx(1 / 2)
    third, mesh = om.column(3.0), om.column(49.0)
    assert om.orders[third] == 3.0 and om.orders[mesh] == 49.0
    np.testing.assert_allclose(om.amplitude[:, third], 2.0, rtol=0.01)
    np.testing.assert_allclose(om.amplitude[:, mesh], 0.5, rtol=0.01)
    np.testing.assert_allclose(om.amplitude[:, third + 1], 1.0, rtol=0.01)  # Hann: half the line one bin away
    lines = [c + d for c in (third, mesh) for d in (-1, 0, 1)]
    others = np.delete(om.amplitude, lines, axis=1)
    assert others.max() < 0.01 * 2.0  # nothing smeared: the ramp does not spread the orders
    np.testing.assert_allclose(om.speed_hz, F0 + (F1 - F0) * om.t_s / RAMP_S, rtol=1e-9)
    assert om.speed_hz[0] / om.speed_hz[-1] > 1.5  # the line at 3 f_r moved from ~2.7 Hz to ~1.5 Hz in Hz


def test_a_speed_that_is_not_positive_is_refused() -> None:
    with pytest.raises(ValueError, match="speed > 0"):
        order_map(np.zeros(4096), FS, 0.0, np.array([0.0, 1.0]), np.array([1.0, 0.0]))


def test_the_monitor_order_spectra_hold_the_orders_through_a_ramp() -> None:
    """ConditionMonitor told the speed at every block (as RotorState does) gives, with each spectrum, order
    spectra whose 3rd order holds 2.0 (2 %) all through the 55 -> 27 r/min ramp."""
    from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo
    from roadheader_twin.monitor.core import ConditionMonitor

    t = np.arange(round(RAMP_S * FS)) / FS
    x = 2.0 * np.sin(2 * np.pi * 3 * analytic_angle(t))
    info = (SensorChannelInfo("head.ax", "head", "+X", "m/s^2", 0.01, 1e-3, 800.0),)
    monitor = ConditionMonitor()
    found = []
    for k in range(0, t.size, 128):
        t_end = (k + 127) / FS
        monitor.set_rotation(F0 + (F1 - F0) * t_end / RAMP_S)
        update = monitor.feed(SensorBlock(k, FS, info, x[None, k : k + 128]))
        if update.order_spectra is not None:
            (spectrum,) = update.order_spectra.spectra
            assert spectrum.frequencies[1] - spectrum.frequencies[0] == 0.5  # orders, resolution 1/2
            found.append(spectrum.values[int(np.argmin(np.abs(spectrum.frequencies - 3.0)))])
    assert len(found) >= 10
    np.testing.assert_allclose(found, 2.0, rtol=0.02)
