# fp6_paper (the paper calibration, config/fp6_paper.yaml) with the cutting arm as a modal model (docs/model.md
# S-B1..S-B5) in place of the one lumped boom mode: slew and lift on the cylinders and first bending per plane,
# their frequencies on Table 3's 3.4, 8 (x) and 9 (y) Hz points, their damping and the cutting power refitted to
# Table 2 (issue 18 §1). Overlay on xtr260.yaml; run it as `--condition fp6_paper_boom`. NOT the MODEL.md default.
# Every value of fp6_paper not listed below is fp6_paper's (the overlay repeats them: an overlay is on xtr260.yaml).
condition: fp6_paper_boom
provenance:
  made_by: >-
    two steps. 1: the four modes' frequencies without the rotor solved so that their frequencies with the rotor
    at the spline end (boom.loaded_mode_frequencies) sit on the Table 3 points calibrate pairs them with
    (targets.mode_targets: slew, lift -> 3.4 Hz; bend_x -> 8 Hz, started below 8.5 Hz, the horizontal section
    being the softer; bend_y -> 9 Hz), modal masses: bending 2400 kg (fp6_paper's fitted m_s), rigid 5100 kg (the
    beam model), bending damping 0.11 (fp6_paper's xi_s). 2: roadheader-twin calibrate --condition fp6_paper
    --set shell.boom.enabled=true --set (the step-1 values) --reference paper --fit shell.boom.slew_xi
    --fit shell.boom.lift_xi --fit load.P_cut --seeds 4 --duration 10 --max-steps 8 --workers 2 --out DIR
  why_fewer_keys: >-
    the full default set with the boom (16 keys) needs ~17 runs per Jacobian column step and did not fit into the
    time of this change on the shared machine (load average 25 on 2 cores: one 9-key step took ~10 min); the load
    and impact keys stay fp6_paper's, the frequencies are fixed by Table 3 (step 1), the new modes' damping and
    the cutting power carry the level
  commit: e73c113 (branch boom, 2026-12-18; values rounded to 2-3 digits from the run's calibrated.yaml)
  objective: {chi2_start: 69.62, chi2_final: 12.92, entries: 10, evaluations: 31, seeds: "1-4", duration_s: 10}
  entries: >-
    ln RMS and ln max of shell.ax, shell.ay, cutting_arm.ay against Table 2 (horizontal cutting) and the four
    modes' ln frequencies against their Table 3 points (sigma half a bin; residuals 0.00-0.01 after step 1)
  fit: {slew_xi: 0.0702, lift_xi: 0.29998, P_cut: 158330.0}
  tolerance: {rms: 0.10, max: 0.25, why: "issue 9's acceptance, as fp6_paper"}
  table2_check: # m/s^2, this file as shipped, benchmarks/check_condition.py, accelerated step, 20 s per seed
    seeds_1_4: {shell.ax: [6.776, 30.19], shell.ay: [6.314, 33.76], cutting_arm.ay: [3.051, 16.00]}
    seeds_101_104: {shell.ax: [6.739, 31.22], shell.ay: [6.663, 30.16], cutting_arm.ay: [3.220, 14.50]}
    columns: [rms, max]
    against_paper_1_4: "RMS +1.6 / -7.7 / +11.4 %, max -8.2 / -7.8 / +18.5 % (x / y / arm)"
    against_paper_101_104: "RMS +1.0 / -2.6 / +17.5 %, max -5.1 / -17.6 / +7.4 %"
  table3: >-
    within one E-T8 bin (0.65 Hz), seed-mean PSD of seeds 1-4 x 20 s: shell.ax 1.9, 3.4, 9 (3 of 7; fp6_paper 2:
    1.9, 9), shell.ay 1.9, 3.4, 9 (3; fp6_paper 3: 1.9, 9, 50), cutting_arm.ay 1.9, 3.4, 9, 230 (4; fp6_paper 3),
    10 of 21 against 8. Seeds 101-104: 4 / 3 / 2 (x gains 50 Hz, the arm loses 9 Hz). Not explained: 0.8 Hz
    (within a bin of f_r, a once-per-revolution line the twin does not have), 8 Hz on x although bend_x sits at
    8.0 Hz (its damped peak merges with the 9 Hz region: the x PSD peaks at 8.75-9.0 Hz), 8 Hz on y and 7 Hz on
    the arm (the planes do not couple, docs/model.md S-B5), 1.3 Hz on the arm, 250 Hz (the gear mesh)
  caveat: >-
    no parameter is identifiable from Table 2 (lift_xi and P_cut correlate beyond 0.95; every damping interval
    spans its range); the modal masses are assumptions (beam model, fp6_paper). The arm channel reads at least
    0.432 of the spline end's y (S-H4) and 0.6 of the lift mode (S-B4), so it sits above Table 2's ratio 0.40.
drive:
  speed_rpm: 55.0
  swing_m_per_min: 1.5
load:
  k_Y: 0.8
  V_Z: 0.33
  V_Y: 0.68
  alpha: 79.0
  P_cut: 158000.0        # W, refitted [A-L1] (fp6_paper: 185 kW)
  impacts:
    enabled: true
    rate_hz: 0.51
    amplitude: 0.28
    duration_s: 0.0169
rotor:
  xi_h: 0.033
shell:
  enabled: true          # [S-H1]
  m_s: 2400.0            # unused with the boom on (fp6_paper's lumped mode, kept for reference)
  k_s: 1.52e7
  xi_s: 0.11
  boom:
    enabled: true        # [S-B1]
    slew_hz: 4.12        # Hz without the rotor: 3.4 Hz with it [S-B1]
    slew_mass: 5100.0    # kg, the beam model [S-B5]
    slew_xi: 0.070       # refitted [S-B2]
    bend_x_hz: 10.01     # Hz without the rotor: 8.0 Hz with it [S-B1]
    bend_x_mass: 2400.0  # kg, fp6_paper's m_s
    bend_x_xi: 0.11      # fp6_paper's xi_s [S-B2]
    lift_hz: 4.10        # Hz without the rotor: 3.4 Hz with it [S-B1]
    lift_mass: 5100.0    # kg
    lift_xi: 0.30        # refitted [S-B2] (at the top of its range)
    bend_y_hz: 11.31     # Hz without the rotor: 9.0 Hz with it [S-B1]
    bend_y_mass: 2400.0  # kg
    bend_y_xi: 0.11      # [S-B2]
integrator:
  step_control: period_error
