"""The follower: machine-state samples -> operating-point requests for the twin, with plausibility (S-T2, S-T3).

`Follower.offer(sample, now_s)` judges one sample of the machine (`now_s`: the wall time it arrived, s):

* plausible: its head speed and motor power moved from the last accepted sample by no more than the rate
  limits allow (|dv| <= rate x dt + noise allowance, S-T2; defaults in FollowerSettings: 60 r/min/s + 1 r/min,
  500 kW/s + 150 kW - the chi-square cutting load scatters by ~40 kW rms from one 0.1 s block to the next
  at fp10, so only a glitch, a trip or a unit error jumps further), its speed lies in `speed_range_rpm`, and
  it is newer than the last accepted one. It is accepted; if the operating point it implies (speed, swing,
  rock f) differs from the last request by more than a deadband, a request is made (a field the machine
  does not report is NaN: the twin keeps its value).
  A sample at the same instant as the last accepted one is a repeat (an OPC UA server resends its values
  after a reconnection): plausible within the noise allowances.
* implausible (a jump, an out-of-range or out-of-order sample): it is **held** - the twin keeps its operating
  point - flagged STALE and counted. A jump that the next `confirm_samples` samples confirm (each plausible
  against the one before) is real - a trip, a gear change - and the newest of them is accepted.

`check(now_s)`: telemetry that has not arrived for `stale_after_s` (wall s) is STALE (counted once per
outage); the twin holds meanwhile, and the next plausible sample ends it. A sequence gap counts the missing
samples as lost. Nothing here raises on bad telemetry: it is judged, counted and reported (`status`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from roadheader_twin.io.wire.messages import Fields, header_fields
from roadheader_twin.telemetry.sample import MachineSample

OK, WARN, ERROR, STALE = 0, 1, 2, 3  # diagnostic_msgs/DiagnosticStatus levels
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR", STALE: "STALE"}
STATUS_NAME = "machine_follower: telemetry"


@dataclass(frozen=True)
class FollowerSettings:
    """Plausibility limits and deadbands of the follower (S-T2, S-T3); rates per s of the source's time."""

    stale_after_s: float = 1.0  # wall s without a sample before the telemetry is STALE
    max_speed_rate_rpm_per_s: float = 60.0  # r/min per s: the head's drive cannot change faster
    speed_noise_rpm: float = 1.0  # r/min allowed on top of the rate (encoder / filter noise)
    max_power_rate_kw_per_s: float = 500.0  # kW per s: the cutting motor's power cannot change faster
    power_noise_kw: float = 150.0  # kW on top of the rate: the cutting load's own block-to-block scatter
    speed_range_rpm: tuple[float, float] = (0.0, 120.0)  # r/min a head speed must lie in
    confirm_samples: int = 3  # consecutive samples that make a jump real
    speed_deadband_rpm: float = 0.2  # r/min: a smaller change makes no request
    swing_deadband_m_per_min: float = 0.02  # m/min
    rock_deadband_f: float = 0.05  # Protodyakonov f
    ramp_s: float = 0.0  # s, ramp of each request (0: a step at the next block)

    def check(self) -> None:
        """ValueError naming the first setting out of range."""
        positive = ("stale_after_s", "max_speed_rate_rpm_per_s", "max_power_rate_kw_per_s")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value}: expected a finite number > 0")
        for name in ("speed_noise_rpm", "power_noise_kw", "speed_deadband_rpm", "swing_deadband_m_per_min",
                     "rock_deadband_f", "ramp_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} = {value}: expected a finite number >= 0")
        low, high = self.speed_range_rpm
        if not (math.isfinite(low) and math.isfinite(high) and 0 <= low < high):
            raise ValueError(f"speed_range_rpm = [{low}, {high}]: expected 0 <= low < high, finite")
        if self.confirm_samples < 1:
            raise ValueError(f"confirm_samples = {self.confirm_samples}: expected an integer >= 1")


@dataclass(frozen=True)
class OperatingPointRequest:
    """What the follower asks of the twin: NaN = keep the present value. Units r/min, m/min, f, s."""

    request_id: int
    speed_rpm: float
    swing_m_per_min: float
    rock_f: float
    ramp_s: float
    sample_t_s: float  # the source time of the sample it follows


@dataclass
class FollowerCounts:
    """What the follower has seen (reported on /diagnostics)."""

    samples: int = 0
    accepted: int = 0
    held: int = 0  # implausible samples held (jumps, out of range, out of order)
    confirmed_jumps: int = 0
    stale_episodes: int = 0  # outages longer than stale_after_s
    lost: int = 0  # samples missing by the sources' sequence numbers
    requests: int = 0


@dataclass
class Follower:
    """Judges machine samples and makes operating-point requests (module text)."""

    settings: FollowerSettings = field(default_factory=FollowerSettings)
    counts: FollowerCounts = field(default_factory=FollowerCounts)
    last_accepted: MachineSample | None = None
    last_request: OperatingPointRequest | None = None
    last_received_s: float | None = None  # wall s
    reason: str = "no telemetry yet"  # why the telemetry is not OK ("" when it is)
    stale: bool = True
    _candidates: list[MachineSample] = field(default_factory=list)
    _last_sequence: int | None = None

    def offer(self, sample: MachineSample, now_s: float) -> OperatingPointRequest | None:
        """Judge one sample that arrived at wall time now_s; the request it causes, if any."""
        self.counts.samples += 1
        self.last_received_s = now_s
        self._count_gap(sample)
        why = self._implausible(sample, self.last_accepted)
        if why:
            return self._hold(sample, why)
        self._candidates.clear()
        return self._accept(sample)

    def check(self, now_s: float) -> bool:
        """True if the telemetry is STALE at wall time now_s (no sample for stale_after_s, or held)."""
        if self.last_received_s is None:
            return True
        silent = now_s - self.last_received_s
        if silent > self.settings.stale_after_s:
            if not self.reason.startswith("no telemetry"):  # a new outage
                self.counts.stale_episodes += 1
            self.stale = True
            self.reason = f"no telemetry for {silent:.1f} s (stale_after_s {self.settings.stale_after_s:g})"
        return self.stale

    # ------------------------------------------------------------------------------------------- judging

    def _count_gap(self, sample: MachineSample) -> None:
        if self._last_sequence is not None and sample.sequence > self._last_sequence + 1:
            self.counts.lost += sample.sequence - self._last_sequence - 1
        self._last_sequence = max(sample.sequence, self._last_sequence or 0)

    def _implausible(self, sample: MachineSample, reference: MachineSample | None) -> str:
        """Why `sample` is implausible after `reference` ("" if it is plausible)."""
        s = self.settings
        speed = sample.head_speed_rpm
        low, high = s.speed_range_rpm
        if math.isfinite(speed) and not low <= speed <= high:
            return f"head speed {speed:g} r/min outside [{low:g}, {high:g}]"
        if reference is None:
            return ""
        dt = sample.t_s - reference.t_s
        if dt < 0 or math.isnan(dt):
            return f"sample at {sample.t_s:.3f} s not after the last accepted one ({reference.t_s:.3f} s)"
        # dt == 0: the same instant again (an OPC UA server resends its values after a reconnection): a
        # repeat, plausible within the noise allowances
        limits = (
            ("head speed", "head_speed_rpm", "r/min", s.max_speed_rate_rpm_per_s, s.speed_noise_rpm),
            ("motor power", "motor_power_kw", "kW", s.max_power_rate_kw_per_s, s.power_noise_kw),
        )
        for label, name, unit, rate, noise in limits:
            new, old = getattr(sample, name), getattr(reference, name)
            if math.isfinite(new) and math.isfinite(old) and abs(new - old) > rate * dt + noise:
                return (f"{label} jumped {old:g} -> {new:g} {unit} in {dt:.3g} s "
                        f"(limit {rate:g} {unit}/s + {noise:g} {unit})")
        return ""

    def _hold(self, sample: MachineSample, why: str) -> OperatingPointRequest | None:
        """Hold an implausible sample; accept it once confirm_samples consistent samples confirm the jump."""
        self.counts.held += 1
        previous = self._candidates[-1] if self._candidates else None
        if previous is not None and self._implausible(sample, previous):
            self._candidates.clear()
        if not self._implausible(sample, None):  # in range: it may start or continue a confirmed jump
            self._candidates.append(sample)
        if len(self._candidates) >= self.settings.confirm_samples:
            self._candidates.clear()
            self.counts.held -= 1  # the newest is accepted after all
            self.counts.confirmed_jumps += 1
            return self._accept(sample)
        self.stale = True
        self.reason = f"held: {why}"
        return None

    def _accept(self, sample: MachineSample) -> OperatingPointRequest | None:
        self.counts.accepted += 1
        self.last_accepted = sample
        self.stale = False
        self.reason = ""
        wanted = (sample.head_speed_rpm, sample.swing_m_per_min, sample.effective_rock_f)
        if not any(math.isfinite(v) for v in wanted):
            return None
        if self.last_request is not None and not self._changed(wanted, self.last_request):
            return None
        self.counts.requests += 1
        request = OperatingPointRequest(self.counts.requests, *wanted, self.settings.ramp_s, sample.t_s)
        self.last_request = request
        return request

    def _changed(self, wanted: tuple[float, float, float], last: OperatingPointRequest) -> bool:
        s = self.settings
        bands = (s.speed_deadband_rpm, s.swing_deadband_m_per_min, s.rock_deadband_f)
        before = (last.speed_rpm, last.swing_m_per_min, last.rock_f)
        for new, old, band in zip(wanted, before, bands, strict=True):
            if math.isfinite(new) and (not math.isfinite(old) or abs(new - old) > band):
                return True
        return False

    # ------------------------------------------------------------------------------------------- reporting

    def level(self, now_s: float) -> int:
        """OK, or STALE (held or silent) at wall time now_s."""
        return STALE if self.check(now_s) else OK

    def status_fields(self, now_s: float, hardware_id: str = "machine") -> Fields:
        """diagnostic_msgs/DiagnosticStatus fields of the telemetry at wall time now_s."""
        level = self.level(now_s)
        message = "OK: following the machine" if level == OK else f"STALE: {self.reason}; the twin holds"
        last = self.last_accepted
        values = {**{k: str(v) for k, v in self.counts.__dict__.items()}}
        if last is not None:
            values["head_speed_rpm"] = f"{last.head_speed_rpm:.6g}"
            values["motor_power_kw"] = f"{last.motor_power_kw:.6g}"
            values["last_sample_t_s"] = f"{last.t_s:.6f}"
        return {
            "level": level,
            "name": STATUS_NAME,
            "message": message,
            "hardware_id": hardware_id,
            "values": [{"key": k, "value": v} for k, v in values.items()],
        }


def operating_point_request_fields(request: OperatingPointRequest, stamp_ns: int) -> Fields:
    """roadheader_twin_msgs/OperatingPoint fields of a request (header.stamp: when it was sent)."""
    return {
        "header": header_fields(stamp_ns, ""),
        "request_id": request.request_id,
        "speed_rpm": request.speed_rpm,
        "swing_m_per_min": request.swing_m_per_min,
        "rock_f": request.rock_f,
        "ramp_s": request.ramp_s,
        "source": "telemetry",
        "accepted": False,
        "reason": "",
        "first_load_index": 0,
    }
