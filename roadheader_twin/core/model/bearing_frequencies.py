"""Defect frequencies of a rolling bearing with its outer ring fixed (eq 15, E-M2, A-B1). Pure arithmetic: the
monitor and the envelope analysis import it without the model's numba kernels (model.signatures re-uses it)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class DefectFrequencies:
    """The four defect frequencies of a rolling bearing with its outer ring fixed, in Hz: FTF (cage), BPFO,
    BPFI, BSF (roller spin relative to the cage; a roller defect strikes both races, so it shows at 2 BSF)."""

    ftf: float
    bpfo: float
    bpfi: float
    bsf: float


def defect_frequencies(n_rollers: int, ratio: float, f_r: float) -> DefectFrequencies:
    """FTF = c f_r, BPFO = N_b FTF, BPFI = N_b (f_r - FTF) and BSF = 2 c (1 - c) / (1 - 2 c) f_r with
    c = r / (R + r) (eq 15, A-B1). BSF is the classical (D / 2d)(1 - (d / D)^2) f_r at zero contact angle with
    pitch diameter D = R + r and roller diameter d = R - r, written in c."""
    ftf = ratio * f_r
    return DefectFrequencies(
        ftf=ftf,
        bpfo=n_rollers * ftf,
        bpfi=n_rollers * (f_r - ftf),
        bsf=2.0 * ratio * (1.0 - ratio) / (1.0 - 2.0 * ratio) * f_r,
    )
