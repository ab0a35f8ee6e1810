"""Write a calibration's three files: calibration.json, calibrated.yaml and report.html."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from roadheader_twin.calibrate.outputs.overlay import write_overlay
from roadheader_twin.calibrate.outputs.report import write_report
from roadheader_twin.calibrate.outputs.summary import FILE, calibration_summary
from roadheader_twin.output import write_json

if TYPE_CHECKING:
    from roadheader_twin.calibrate.outcome import CalibrationOutcome


def write_outputs(outcome: CalibrationOutcome) -> dict[str, Path]:
    """DIR/calibration.json, DIR/calibrated.yaml (read back by the loader) and DIR/report.html."""
    out = outcome.request.out
    out.mkdir(parents=True, exist_ok=True)
    summary = calibration_summary(outcome)
    files = {"summary": out / FILE}
    write_json(files["summary"], summary)
    fitted = ", ".join(f"{e.key} = {e.value:.5g}" for e in outcome.estimates)
    header = [
        f"roadheader-twin calibrate: {outcome.request.condition} fitted to {outcome.problem.targets.name}",
        f"fitted: {fitted}",
        f"objective chi^2 {outcome.start.chi2:.4g} -> {outcome.fit.best.chi2:.4g}; details in {FILE}",
    ]
    files["overlay"] = write_overlay(out, outcome.request.condition, outcome.request.overrides, outcome.estimates,
                                     header)
    files["report"] = write_report(outcome, summary, out)
    return files
