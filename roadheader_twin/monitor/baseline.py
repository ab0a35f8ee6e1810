"""Baselines: the twin's healthy distribution of the monitor's indicators and the alarm levels it gives
(docs/sync.md "Baselines", docs/monitoring.md). No ROS, no Dask: `roadheader-twin baseline` (sweep/baseline.py)
fills it from runs on the sweep engine; the monitor loads it (MonitorSettings.baseline).

Per operating point and channel, for each indicator the monitor computes over its rolling window (`rms`,
`velocity_rms`, one `band_rms_LO_HI` per acceleration band) the baseline holds the distribution of the window
values of the healthy twin over every block of every seed (the monitor's own numbers: sweep/baseline.py feeds
the runs' SensorBlocks through ConditionMonitor): mean, standard deviation, quantiles, and

* `alert` / `trip`: the `alert_quantile` / `trip_quantile` (default 0.99 / 0.999) of the pooled window values;
* `alert_ci` / `trip_ci`: their distribution-free 95 % confidence interval from order statistics of the
  independent windows only (non-overlapping windows: n = seeds x floor(duration / window_s); overlapping
  windows are correlated and not counted). The interval [x_(r), x_(s)] with r, s the 2.5 % / 97.5 % points
  of Binomial(n, q); a bound beyond the sample is null.
* `diff_alert` / `diff_trip`: the same quantiles of |X_a - X_b| over pairs of different seeds at the same
  window: the twin's own seed-to-seed scatter, against which a residual machine - twin is judged
  (monitor/residuals.py).

A quantile q needs n >= ln(1 - 0.95) / ln(q) independent windows (q = 0.99: 299, q = 0.999: 2995): with fewer,
even the largest window is not above the q-quantile with 95 % confidence. `required_windows` gives it and the
command refuses fewer (exit 2).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml
from scipy.stats import binom

from roadheader_twin.errors import TwinError
from roadheader_twin.monitor.alarms import AlarmLimits

FloatArray = npt.NDArray[np.float64]
KIND = "roadheader_twin baseline"
VERSION = 1
CONFIDENCE = 0.95
QUANTILES = (0.5, 0.9, 0.99, 0.999)
ALARM_INDICATOR = "velocity_rms"  # the indicator the monitor's alarm levels judge
MAX_FILE_BYTES = 8_000_000


class BaselineError(TwinError, ValueError):
    """A baseline file or request is unusable (one line naming file and key; exit code 2)."""

    exit_code = 2


def band_indicator(lo: float, hi: float) -> str:
    """Indicator name of the acceleration band RMS over [lo, hi] Hz, e.g. band_rms_2_10."""
    return f"band_rms_{lo:g}_{hi:g}"


def indicator_names(band_edges_hz: Sequence[float]) -> tuple[str, ...]:
    """rms, velocity_rms and one band indicator per band, in this order."""
    return ("rms", ALARM_INDICATOR, *(band_indicator(a, b) for a, b in itertools.pairwise(band_edges_hz)))


def required_windows(quantile: float, confidence: float = CONFIDENCE) -> int:
    """Fewest independent windows whose largest is above the `quantile` with probability `confidence`."""
    if not 0.0 < quantile < 1.0:
        raise BaselineError(f"quantile {quantile:g}: expected 0 < q < 1")
    return math.ceil(math.log(1.0 - confidence) / math.log(quantile))


def order_statistic_ci(independent: FloatArray, quantile: float) -> tuple[float | None, float | None]:
    """Distribution-free two-sided 95 % interval of the quantile from n independent samples (None: beyond)."""
    n = independent.size
    if n == 0:
        return None, None
    ordered = np.sort(independent)
    tail = (1.0 - CONFIDENCE) / 2.0
    r = int(binom.ppf(tail, n, quantile))  # x_(r) with 1-based r: P(Bin < r) <= tail
    s = int(binom.ppf(1.0 - tail, n, quantile)) + 1
    lo = float(ordered[r - 1]) if r >= 1 else None
    hi = float(ordered[s - 1]) if s <= n else None
    return lo, hi


@dataclass(frozen=True)
class IndicatorLevels:
    """The healthy distribution of one indicator of one channel (the indicator's unit)."""

    n_windows: int
    n_independent: int
    mean: float
    sd: float
    quantiles: tuple[tuple[float, float], ...]  # (q, value)
    alert: float
    trip: float
    alert_ci: tuple[float | None, float | None]
    trip_ci: tuple[float | None, float | None]
    diff_alert: float
    diff_trip: float

    def to_dict(self) -> dict[str, Any]:
        """Plain data for the YAML file."""
        return {
            "n_windows": self.n_windows,
            "n_independent": self.n_independent,
            "mean": self.mean,
            "sd": self.sd,
            "quantiles": [[q, v] for q, v in self.quantiles],  # [q, value]
            "alert": self.alert,
            "trip": self.trip,
            "alert_ci": list(self.alert_ci),
            "trip_ci": list(self.trip_ci),
            "diff_alert": self.diff_alert,
            "diff_trip": self.diff_trip,
        }


def moving_average(values: FloatArray, length: int) -> FloatArray:
    """Mean of each run of `length` consecutive values (len - length + 1 values; none if shorter)."""
    v = np.asarray(values, dtype=np.float64)
    if length <= 1:
        return v
    if v.size < length:
        return np.zeros(0)
    c = np.concatenate([[0.0], np.cumsum(v)])
    return np.asarray((c[length:] - c[:-length]) / length, dtype=np.float64)


def seed_differences(per_seed: Sequence[FloatArray], average: int) -> FloatArray:
    """|A - B| of the `average`-block moving means of every pair of seeds, window by window."""
    means = [moving_average(np.asarray(v, dtype=np.float64), average) for v in per_seed]
    diffs = [np.abs(a[: min(a.size, b.size)] - b[: min(a.size, b.size)]) for a, b in itertools.combinations(means, 2)]
    diff = np.concatenate(diffs) if diffs else np.zeros(0)
    return np.asarray(diff[np.isfinite(diff)], dtype=np.float64)


def levels_of(
    per_seed: Sequence[FloatArray], hop: int, alert_quantile: float, trip_quantile: float, average: int = 1
) -> IndicatorLevels:
    """IndicatorLevels of one indicator from its window values per seed (one per block, full windows only);
    `hop` blocks per window length gives the independent (non-overlapping) windows; `average` blocks the
    moving mean the residuals compare (diff_alert, diff_trip)."""
    pooled = np.concatenate([np.asarray(v, dtype=np.float64) for v in per_seed])
    pooled = pooled[np.isfinite(pooled)]
    if pooled.size == 0:
        raise BaselineError("no finite window values: the runs are shorter than one monitor window")
    independent = np.concatenate([np.asarray(v, dtype=np.float64)[::hop] for v in per_seed])
    independent = independent[np.isfinite(independent)]
    diff = seed_differences(per_seed, average)
    d_alert, d_trip = (
        (float(np.quantile(diff, alert_quantile)), float(np.quantile(diff, trip_quantile)))
        if diff.size
        else (math.nan, math.nan)
    )
    return IndicatorLevels(
        n_windows=int(pooled.size),
        n_independent=int(independent.size),
        mean=float(np.mean(pooled)),
        sd=float(np.std(pooled, ddof=1)) if pooled.size > 1 else 0.0,
        quantiles=tuple((q, float(np.quantile(pooled, q))) for q in QUANTILES),
        alert=float(np.quantile(pooled, alert_quantile)),
        trip=float(np.quantile(pooled, trip_quantile)),
        alert_ci=order_statistic_ci(independent, alert_quantile),
        trip_ci=order_statistic_ci(independent, trip_quantile),
        diff_alert=d_alert,
        diff_trip=d_trip,
    )


@dataclass(frozen=True)
class ChannelBaseline:
    """One channel at one operating point: its units and the levels of each indicator."""

    unit: str
    velocity_unit: str
    indicators: Mapping[str, IndicatorLevels]


@dataclass(frozen=True)
class BaselinePoint:
    """One operating point: where it was computed and the channels' healthy distributions."""

    condition: str
    overrides: tuple[str, ...]
    params: Mapping[str, Any]
    speed_rpm: float
    swing_m_per_min: float
    seeds: tuple[int, ...]
    duration_s: float
    channels: Mapping[str, ChannelBaseline]

    def limits(self, channel: str, template: AlarmLimits) -> AlarmLimits | None:
        """The alarm limits of `channel` (velocity RMS alert/trip, the template's deadband, duration,
        latching), None if the baseline does not hold it."""
        base = self.channels.get(channel)
        levels = base.indicators.get(ALARM_INDICATOR) if base is not None else None
        if levels is None or not 0 < levels.alert <= levels.trip:
            return None
        return AlarmLimits(levels.alert, levels.trip, template.deadband, template.min_duration_s, template.latching)


@dataclass(frozen=True)
class Baseline:
    """A baseline file: the monitor settings it was computed with, the quantiles, the operating points."""

    window_s: float
    velocity_band_hz: tuple[float, float]
    band_edges_hz: tuple[float, ...]
    alert_quantile: float
    trip_quantile: float
    points: tuple[BaselinePoint, ...]
    residual_window_s: float = 5.0  # s, moving mean of the window values the residuals compare
    source: str = field(default="", compare=False)

    def point_for(self, speed_rpm: float) -> BaselinePoint:
        """The operating point nearest in head speed (the first one if the speed is unknown)."""
        if not math.isfinite(speed_rpm):
            return self.points[0]
        return min(self.points, key=lambda p: abs(p.speed_rpm - speed_rpm))

    def mismatch(self, window_s: float, velocity_band_hz: tuple[float, float], band_edges_hz: Sequence[float]) -> str:
        """Why a monitor with these settings cannot use this baseline ("" if it can)."""
        if not math.isclose(window_s, self.window_s) or tuple(velocity_band_hz) != self.velocity_band_hz or tuple(
            band_edges_hz
        ) != self.band_edges_hz:
            return (
                f"baseline {self.source or '(in memory)'} was computed with window_s {self.window_s:g}, velocity band "
                f"{list(self.velocity_band_hz)} Hz, band edges {list(self.band_edges_hz)} Hz; the monitor has "
                f"{window_s:g}, {list(velocity_band_hz)}, {list(band_edges_hz)}: recompute it with these settings"
            )
        return ""

    def to_dict(self) -> dict[str, Any]:
        """Plain data for the YAML file."""
        return {
            "kind": KIND,
            "version": VERSION,
            "monitor": {
                "window_s": self.window_s,
                "velocity_band_hz": list(self.velocity_band_hz),
                "band_edges_hz": list(self.band_edges_hz),
            },
            "alert_quantile": self.alert_quantile,
            "trip_quantile": self.trip_quantile,
            "confidence": CONFIDENCE,
            "residual_window_s": self.residual_window_s,
            "points": [
                {
                    "condition": p.condition,
                    "overrides": list(p.overrides),
                    "params": dict(p.params),
                    "speed_rpm": p.speed_rpm,
                    "swing_m_per_min": p.swing_m_per_min,
                    "seeds": list(p.seeds),
                    "duration_s": p.duration_s,
                    "channels": {
                        name: {
                            "unit": c.unit,
                            "velocity_unit": c.velocity_unit,
                            "indicators": {k: v.to_dict() for k, v in c.indicators.items()},
                        }
                        for name, c in p.channels.items()
                    },
                }
                for p in self.points
            ],
        }


def write_baseline(baseline: Baseline, path: Path) -> None:
    """Write the baseline as YAML (atomically: a temporary file renamed)."""
    text = "# roadheader-twin baseline: the healthy twin's indicator distributions and alarm levels " \
           "(docs/sync.md)\n" + yaml.safe_dump(baseline.to_dict(), sort_keys=False, width=120)
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


# ------------------------------------------------------------------------------------------- reading


class _Reader:
    """Typed access to the parsed YAML with one-line errors naming the file and the key."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, what: str) -> BaselineError:
        return BaselineError(f"baseline {self.source}: {key}: {what}")

    def mapping(self, data: Any, key: str) -> Mapping[str, Any]:
        if not isinstance(data, Mapping):
            raise self.fail(key, f"expected a mapping, got {type(data).__name__}")
        return data

    def number(self, data: Mapping[str, Any], name: str, key: str, *, optional: bool = False) -> float:
        value = data.get(name)
        if value is None and optional:
            return math.nan
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(f"{key}.{name}", f"expected a number, got {value!r}")
        return float(value)

    def numbers(self, data: Mapping[str, Any], name: str, key: str) -> tuple[float, ...]:
        value = data.get(name)
        if not isinstance(value, list) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value
        ):
            raise self.fail(f"{key}.{name}", f"expected a list of numbers, got {value!r}")
        return tuple(float(v) for v in value)

    def bound(self, value: Any, key: str) -> float | None:
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f"expected a number or null, got {value!r}")
        return float(value)


def _levels(r: _Reader, data: Any, key: str) -> IndicatorLevels:
    d = r.mapping(data, key)
    alert, trip = r.number(d, "alert", key), r.number(d, "trip", key)
    if not 0 <= alert <= trip:
        raise r.fail(key, f"expected 0 <= alert <= trip, got alert {alert:g}, trip {trip:g}")
    cis = []
    for name in ("alert_ci", "trip_ci"):
        ci = d.get(name, [None, None])
        if not isinstance(ci, list) or len(ci) != 2:
            raise r.fail(f"{key}.{name}", f"expected [lo, hi], got {ci!r}")
        cis.append((r.bound(ci[0], f"{key}.{name}"), r.bound(ci[1], f"{key}.{name}")))
    quantiles = d.get("quantiles", [])
    if not isinstance(quantiles, list) or not all(isinstance(q, list) and len(q) == 2 for q in quantiles):
        raise r.fail(f"{key}.quantiles", f"expected a list of [q, value], got {quantiles!r}")
    return IndicatorLevels(
        n_windows=int(r.number(d, "n_windows", key)),
        n_independent=int(r.number(d, "n_independent", key)),
        mean=r.number(d, "mean", key),
        sd=r.number(d, "sd", key),
        quantiles=tuple((float(q), float(v)) for q, v in quantiles),
        alert=alert,
        trip=trip,
        alert_ci=cis[0],
        trip_ci=cis[1],
        diff_alert=r.number(d, "diff_alert", key, optional=True),
        diff_trip=r.number(d, "diff_trip", key, optional=True),
    )


def _point(r: _Reader, data: Any, key: str) -> BaselinePoint:
    d = r.mapping(data, key)
    channels = {}
    for name, ch in r.mapping(d.get("channels"), f"{key}.channels").items():
        ck = f"{key}.channels.{name}"
        c = r.mapping(ch, ck)
        inds = r.mapping(c.get("indicators"), f"{ck}.indicators")
        channels[str(name)] = ChannelBaseline(
            unit=str(c.get("unit", "")),
            velocity_unit=str(c.get("velocity_unit", "")),
            indicators={str(k): _levels(r, v, f"{ck}.indicators.{k}") for k, v in inds.items()},
        )
    if not channels:
        raise r.fail(f"{key}.channels", "no channels")
    return BaselinePoint(
        condition=str(d.get("condition", "")),
        overrides=tuple(str(o) for o in d.get("overrides") or ()),
        params=dict(r.mapping(d.get("params") or {}, f"{key}.params")),
        speed_rpm=r.number(d, "speed_rpm", key),
        swing_m_per_min=r.number(d, "swing_m_per_min", key, optional=True),
        seeds=tuple(int(s) for s in d.get("seeds") or ()),
        duration_s=r.number(d, "duration_s", key),
        channels=channels,
    )


def baseline_from_data(data: Any, source: str) -> Baseline:
    """A Baseline from parsed YAML; BaselineError naming the key for anything wrong."""
    r = _Reader(source)
    d = r.mapping(data, "top level")
    if d.get("kind") != KIND:
        raise r.fail("kind", f"expected {KIND!r}, got {d.get('kind')!r} (not a baseline file)")
    if d.get("version") != VERSION:
        raise r.fail("version", f"expected {VERSION}, got {d.get('version')!r}")
    monitor = r.mapping(d.get("monitor"), "monitor")
    band = r.numbers(monitor, "velocity_band_hz", "monitor")
    if len(band) != 2:
        raise r.fail("monitor.velocity_band_hz", f"expected [lo, hi], got {list(band)}")
    points = d.get("points")
    if not isinstance(points, list) or not points:
        raise r.fail("points", "expected a non-empty list of operating points")
    return Baseline(
        window_s=r.number(monitor, "window_s", "monitor"),
        velocity_band_hz=(band[0], band[1]),
        band_edges_hz=r.numbers(monitor, "band_edges_hz", "monitor"),
        alert_quantile=r.number(d, "alert_quantile", "top level"),
        trip_quantile=r.number(d, "trip_quantile", "top level"),
        points=tuple(_point(r, p, f"points[{i}]") for i, p in enumerate(points)),
        residual_window_s=r.number(d, "residual_window_s", "top level"),
        source=source,
    )


def load_baseline(path: str | Path) -> Baseline:
    """Read a baseline YAML file (BaselineError: missing, too large, not YAML, not a baseline, bad key)."""
    from roadheader_twin.core.config import yaml_load

    source = str(path)
    p = Path(path)
    if not p.is_file():
        raise BaselineError(f"baseline {source}: no such file")
    if p.stat().st_size > MAX_FILE_BYTES:
        raise BaselineError(f"baseline {source}: larger than {MAX_FILE_BYTES // 1_000_000} MB")
    try:
        text = p.read_text(encoding="utf-8")
        data = yaml_load(text)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as error:
        raise BaselineError(f"baseline {source}: not a readable YAML file ({' '.join(str(error).split())[:160]})") \
            from None
    except Exception as error:  # yaml_load's own limits (aliases, depth) raise ConfigError
        raise BaselineError(f"baseline {source}: {' '.join(str(error).split())[:200]}") from None
    return baseline_from_data(data, source)
