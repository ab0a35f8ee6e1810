# fp6 calibrated to the paper's wall test (issue 15 §1): the cantilever shell (S-H1..S-H5) and the impact loads
# (S-I1..S-I5) on, their parameters and the load parameters fitted to Table 2 (horizontal cutting) by
# `roadheader-twin calibrate` (docs/calibration.md, "With the shell and the impacts on", run 1). Overlay on
# xtr260.yaml; run it as `--condition fp6_paper` (make run does). NOT the MODEL.md default: that is fp6.
# No value here is a measured property of the machine: six numbers do not identify eleven parameters
# (provenance.caveat); read them as one consistent set that reproduces Table 2.
condition: fp6_paper
provenance:
  made_by: >-
    roadheader-twin calibrate --condition fp6 --set shell.enabled=true --set load.impacts.enabled=true
    --reference paper --seeds 4 --duration 20 --max-steps 30 --out DIR
  commit: >-
    442f4a0 (branch impact, 2026-12-15; the same command on main after the merges, 2026-12-15 14:00 UTC, gave
    the same result to every printed digit: common random numbers). 30 steps was then the default; the default
    is now 15 (chi2 1.74 in 146 evaluations, also inside the tolerance)
  values: >-
    the fitted values of that run as docs/calibration.md reports them, 2-3 significant digits (the run's own
    calibrated.yaml was not kept); the rounded set is what was checked here (table2_check)
  objective: {chi2_start: 182.5, chi2_final: 1.372, entries: 6, evaluations: 315, seeds: "1-4", duration_s: 20}
  entries: ln RMS and ln max of shell.ax, shell.ay, cutting_arm.ay against Table 2 (horizontal cutting)
  step: >-
    calibrated at the accelerated step (integrator.step_control=period_error, 250 us at the start parameters,
    pinned); this file runs with that step control too (integrator below)
  tolerance: {rms: 0.10, max: 0.25, why: "issue 9's acceptance; the paper's noise assumed 5 % / 12.5 % (1 sigma)"}
  table2_paper: # m/s^2, Table 2, horizontal cutting
    shell.ax: {rms: 6.67, max: 32.9}   # cutting head x
    shell.ay: {rms: 6.84, max: 36.6}   # cutting head y
    cutting_arm.ay: {rms: 2.74, max: 13.5}
  table2_fit: # m/s^2, the calibration's result: RMS over seeds 1-4 x 20 s, mean of their maxima
    shell.ax: {rms: 6.679, max: 32.35}
    shell.ay: {rms: 6.583, max: 33.83}
    cutting_arm.ay: {rms: 2.844, max: 14.62}
  table2_check: # m/s^2, this file as shipped (rounded values), benchmarks/check_condition.py, accelerated step
    seeds_1_4: {shell.ax: [6.704, 32.52], shell.ay: [6.596, 33.99], cutting_arm.ay: [2.850, 14.68]}
    seeds_101_116: {shell.ax: [6.466, 27.75], shell.ay: [6.509, 33.63], cutting_arm.ay: [2.812, 14.53]}
    columns: [rms, max]
  table3: >-
    within one E-T8 bin (0.65 Hz): 1.9 and 9 Hz on all three channels, 50 Hz on shell y and the arm; not
    matched: 0.8, 3.4, 8 Hz and the 250 Hz gear mesh (not in the model, MODEL.md section 3)
  caveat: >-
    no parameter is identifiable from Table 2's six numbers (Jacobian rank 4 for 11 parameters; every 95 %
    interval spans its range): another start reaches an equally good fit with another machine (P_cut 275 kW,
    boom mode 7.8 Hz, docs/calibration.md). A level match to one wall test, not the machine's parameters.
drive:
  speed_rpm: 55.0        # rev/min [E-T5], as fp6
  swing_m_per_min: 1.5   # m/min [E-T6], as fp6
load:
  k_Y: 0.8               # [A-L3], as fp6
  V_Z: 0.33              # fitted [A-L4] (fp6: 0.5)
  V_Y: 0.68              # fitted [A-L4] (fp6: 0.5)
  alpha: 79.0            # 1/s, fitted [A-L6] (fp6: auto, 97.2)
  P_cut: 185000.0        # W, fitted [A-L1] (default 260 kW; the machine is rated 200-260 kW)
  impacts:
    enabled: true        # [S-I1]
    rate_hz: 0.51        # 1/s, fitted [S-I2]: about one event per 2 s
    amplitude: 0.28      # fitted [S-I3]: an event adds on average 28 % of the engaged picks' loads
    duration_s: 0.0169   # s, fitted [S-I4]: a ~4.5 cm feature at v_c = 2.65 m/s
rotor:
  xi_h: 0.033            # fitted [A-D2] (default 0.03)
shell:
  enabled: true          # [S-H1]
  m_s: 2400.0            # kg, fitted [S-H1] (default 4000)
  k_s: 1.52e7            # N/m, fitted [S-H1] (default 2.0e7): boom mode ~9.2 Hz
  xi_s: 0.11             # fitted [S-H3] (default 0.05)
integrator:
  step_control: period_error  # the step the calibration ran at (resolved at start: 250 us), 10x the spec's 25 us
                              # fixed step; head RMS within 0.25 % of it (docs/BENCHMARKS.md)
