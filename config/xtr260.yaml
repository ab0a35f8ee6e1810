# XTR06/260 cutting-head rotor: every Table 1 value and every A- parameter of docs/spec/MODEL.md.
# SI units unless stated. Tags: T1 = the paper's Table 1; E-*/A-* = MODEL.md errata / assumptions.
# Overlays (config/fp6.yaml, config/fp10.yaml) set the working condition; --set KEY=VALUE overrides any key.

rotor:
  m1: 350.0              # kg, spindle mass 1 (rear) [T1]
  m2: 469.0              # kg, spindle mass 2 (front) [T1]
  mh: 1307.0             # kg, cutting-head mass [T1]
  I1: 3.19               # kg*m^2, spindle inertia 1 [T1]
  I2: 4.06               # kg*m^2, spindle inertia 2 [T1]
  Ih: 93.53              # kg*m^2, cutting-head inertia [T1]
  kb: 6.14e8             # N/m, spindle bending stiffness [T1]
  kt: 2.39e7             # N*m/rad, spindle torsional stiffness [T1]
  kgc: 3.52e8            # N*m/rad, spline mesh torsional stiffness [T1]
  kh: 1.24e8             # N/m, cutting-head bending stiffness (printed as torsional) [E-T2, A-S1]
  xi_spindle: 0.03       # -, spindle damping ratio, bending and torsion [T1, E-T4, A-D2]
  xi_gc: 0.1             # -, spline mesh damping ratio [T1, A-D2]
  xi_h: 0.03             # -, cutting-head bending damping ratio (spindle value reused) [A-D2]
  xi_bearing: 0.02       # -, rolling-bearing damping ratio xi_c [T1, A-D1]
  spline_teeth: 49       # -, spline teeth z [T1]
  spline_module: 0.005   # m, spline module (not used by the dynamics) [E-T3, A-G7]
  eps_gc: 0.1            # -, mesh-stiffness modulation k_gc(t) = k_gc[1 + eps cos(z(wt + phi2))] [A-S2]
  eps_h: 0.0             # -, same modulation of k_h; 0.05 couples f_m into the lateral motion [A-S3]

bearings:
  kc_scale: 1.0          # -, multiplies both Hertz constants; 10 is the realistic-bearing option [A-B3]
  b1:                    # rear bearing, acts on m1 [A-B2]
    n_rollers: 24        # - [T1]
    kc: 6.52e8           # N/m^1.5 [T1, E-T1]
    clearance: 3.0e-5    # m [T1]
    inner_radius: 0.124  # m, r: pitch 280 mm - roller 32 mm [A-B1]
    outer_radius: 0.156  # m, R [A-B1]
  b2:                    # front bearing, acts on m2 [A-B2]
    n_rollers: 31        # - [T1]
    kc: 8.34e8           # N/m^1.5 [T1, E-T1]
    clearance: 2.0e-5    # m [T1]
    inner_radius: 0.1365 # m [A-B1]
    outer_radius: 0.1635 # m [A-B1]

head:
  layout: helical        # helical (A-G3) | uniform (360/19 deg pitch: constant lateral resultant, option)
  lines: 19              # -, cut lines [A-G1]
  helices: 2             # -, helices 180 deg apart, one pick per line each [T1, A-G1]
  line_spacing: 0.05     # m, s [A-G2]
  r_tip: 0.20            # m, pick-tip radius at the nose [A-G2]
  r_max: 0.50            # m, pick-tip radius of the cylinder (head diameter 1.0 m) [A-G2]
  nose_length: 0.45      # m, length of the elliptical nose [A-G2]
  helix_pitch_deg: 25.0  # deg, angular pitch between consecutive picks of a helix [A-G3]
  engaged_from_deg: -30.0  # deg, engaged arc start relative to +x [A-G5]; -90 is the half-circle option
  engaged_to_deg: 90.0     # deg, engaged arc end [A-G5]

drive:
  speed_rpm: 55.0        # rev/min, cutting-head speed [section 4]
  swing_m_per_min: 1.5   # m/min, swing speed v_b [section 4, E-T6]
  slip: 0.02             # -, motor slip s of the linear torque-slip curve, c_m = Mbar/(s w) [A-T2]

load:
  P_cut: 2.6e5           # W, mean cutting power [A-L1]
  k_Y: 0.8               # -, Ybar = k_Y * Zbar [A-L3]
  V_Z: 0.5               # -, coefficient of variation of Z [A-L4]
  V_Y: 0.5               # -, coefficient of variation of Y [A-L4]
  R_ZY: 0.8              # -, corr(Z, Y) [A-L5]
  rock_f: 6.0            # -, Protodyakonov f of the rock (sigma_c = 10 f MPa) [S-O2]; picks k_Y, V_Z, V_Y in a scenario [S-O3]
  rock_law: held         # held: k_Y, V_Z, V_Y held outside f 6-10 [S-O3] | power: the fp6-fp10 power law continued, f 2-16 [S-O7]
  alpha: auto            # 1/s, decay of the load autocorrelation; auto = w*rbar/(2 h_max) [A-L6]
  C1: 1.4                # -, chip coefficients of eq 8 with h, s in cm [A-L7]
  C2: 0.3                # cm [A-L7]
  C3: 0.15               # - [A-L7]
  dt: 2.5e-4             # s, load time step Delta t_L [A-N2]
  rho_mode: ou           # ou: rho = exp(-alpha dt/2) [E-L2] | uniform: the literal reading, rho ~ U(0,1)
  eta3_mode: ar1         # ar1: eta3 is AR(1) with rho^2 [A-L5] | white: the literal reading
  impacts:               # intermittent impacts on the engaged picks (docs/model.md S-I1..S-I5); off
    enabled: false       # false: MODEL.md's loads (every default result bit-identical) [S-I1]
    rate_hz: 1.0         # 1/s, Poisson rate of events: about one per head revolution (0.92 Hz at fp6) [S-I2]
    amplitude: 0.3       # -, mean event amplitude a (exponential): the pulse adds a x the engaged picks'
                         # loads at its peak; 0.3 = the joint-block/inclusion excess of a 30 % stronger zone [S-I3]
    duration_s: 0.02     # s, half-sine pulse length: a ~5 cm feature at v_c = 2.65 m/s (fp6) [S-I4]

integrator:
  method: newmark        # Newmark average acceleration + full Newton [A-N1]
  dt: 2.5e-5             # s [A-N1]; must divide load.dt; see step_control for the fast, accuracy-controlled step
  tolerance: 1.0e-13     # m or rad, Newton stops when max|dq| < tolerance [A-N1]
  max_iterations: 12     # -, Newton iterations before the step is declared diverged
  output_every: 4        # steps between recorded samples (4 x 25 us = 10 kHz) [A-N7]
  warmup: 0.5            # s simulated before the analysed record and discarded [A-N5]
  max_displacement: 0.01 # m, a lateral displacement beyond this is non-physical: the run stops
  step_control: fixed    # fixed: dt as set | period_error: the largest load.dt/k keeping the period error
                         # (w dt)^2/12 of every linearised mode below control_band_hz under period_error
  period_error: 0.02     # -, bound of the relative period error with step_control: period_error (-> 250 us)
  control_band_hz: 400.0 # Hz, modes that must be resolved to period_error (the head and spindle modes)

sensor:
  sample_rate: 2048.0    # Hz, SCADAS-like acquisition rate; at most the rotor output rate 1/(dt * output_every)
  block_size: 128        # samples per AccelerationBlock
  cutoff_ratio: 0.45     # -, anti-alias low-pass corner as a fraction of sample_rate (8th-order Butterworth);
                         # the corner must lie below half the rotor output rate
  noise_density: 1.0e-3  # (m/s^2)/sqrt(Hz), white sensor noise; 0 switches it off
  sensitivity: 0.0102    # V/(m/s^2), nominal (100 mV/g), recorded in the channel table only
  imu_rate: 50.0         # Hz, rate of the sensor_msgs/Imu dashboard mirrors; at most sample_rate
  seed_offset: 1000      # -, the sensor noise generator is seeded with seed + seed_offset
  mount_hz: 0.0          # Hz, mounted resonance of a stud-mounted accelerometer (base-excited SDOF on the sensed
                         # acceleration); 0 = an ideal sensor (every default result bit-identical) [S-HF3]
  mount_zeta: 0.02       # -, damping ratio of the mounted resonance (Q = 25) [S-HF3]

faults:                  # injectable faults (docs/faults.md, tags F-*); all off by default
  bearing_wear:          # clearance of one bearing growing from onset [F-W1..F-W4]
    bearing: b2          # b1 | b2 [F-W1]
    clearance_rate: 0.0  # m/s, growth after onset; 0 with clearance_final > clearance: a step [F-W2]
    clearance_final: 0.0 # m, clearance reached (cap of the growth); <= the bearing's clearance: none [F-W3]
    onset: 0.0           # s, sim time the wear starts [F-W4]
  race_defect:           # a local dent in one race: rollers over it lose contact deflection [F-D1..F-D7]
    bearing: b2          # b1 | b2 [F-D1]
    race: outer          # outer (fixed in space) | inner (turns with the spindle, E-M2) [F-D2]
    depth: 0.0           # m, dent depth; 0 = off [F-D3]
    width_deg: 4.0       # deg, angular width of the dent seen from the bearing centre [F-D4]
    angle_deg: auto      # deg, dent centre CCW from +x (inner race: at t = 0); auto = load-zone centre [F-D5]
    profile: rectangular # rectangular | cosine (smooth entry and exit) [F-D6]
    onset: 0.0           # s [F-D7]
  lost_picks:            # broken or lost picks [F-P1, F-P2]
    picks: []            # -, 0-based pick numbers (helix k, line j -> k * head.lines + j); [] = off [F-P1]
    onset: 0.0           # s [F-P2]
  unbalance:             # head mass eccentricity: force m e w^2 turning with the head [F-U1..F-U3]
    mass_eccentricity: 0.0  # kg*m, m e; 0 = off [F-U1]
    angle_deg: 0.0       # deg, angle of the eccentric mass in the head frame (CCW from pick 0's beta_0) [F-U2]
    onset: 0.0           # s [F-U3]
  spline_wear:           # worn spline coupling [F-S1..F-S3]
    kgc_loss: 0.0        # -, fraction of k_gc lost: k_gc (1 - kgc_loss) [F-S1]
    eps_gc: 0.0          # -, growth of the mesh modulation: eps = rotor.eps_gc + this [F-S2]
    onset: 0.0           # s [F-S3]

shell:                   # the cantilever shell under the bearings' outer rings (docs/model.md S-H1..S-H5); off
  enabled: false         # false: the rigid shell of MODEL.md (every default result bit-identical) [S-H1]
  m_s: 4000.0            # kg, lumped shell mass at the spline end: ~1/4 of a ~12 t cutting arm (a cantilever's
                         # modal mass) + the gear-case housing [S-H1]
  k_s: 2.0e7             # N/m, lateral boom stiffness at the spline end; with m_s + the rotor's 2126 kg it puts
                         # the boom mode at ~9 Hz, the 8-9 Hz peak of the paper's Table 3 [S-H1]
  xi_s: 0.05             # -, boom damping ratio: welded steel with bolted joints and hydraulic cylinders [S-H3]
  length: 3.0            # m, arm length from the slewing pivot to the spline end (cantilever shape, S-H4)
  boom:                  # the arm as a modal model (docs/model.md S-B1..S-B5); off; on: m_s, k_s, xi_s unused
    enabled: false       # false: the one lumped mode above (every result bit-identical) [S-B1]
    # each mode: frequency Hz of the arm without the rotor (0: left out), modal mass kg at the spline end,
    # damping ratio. Beam model (model/boom_beam.py): 3 m arm, 4000 kg/m, EI 1.8e8 N m^2, gear case 1100 kg,
    # cylinders 2e7 N m/rad about the pivot (docs/model.md S-B5)
    slew_hz: 3.3         # Hz, the arm turning about the turret on the slew cylinders (x) [S-B1]
    slew_mass: 5100.0    # kg, rho A L / 3 + gear case [S-B1]
    slew_xi: 0.05        # - [S-B2]
    bend_x_hz: 11.25     # Hz, first bending, x (the clamped beam; = S-H1's k_s 2e7 N/m on m_s 4000 kg) [S-B1]
    bend_x_mass: 4000.0  # kg [S-B1]
    bend_x_xi: 0.05      # - [S-B2]
    lift_hz: 3.3         # Hz, the arm turning about its lift pivot on the lift cylinders (y) [S-B1]
    lift_mass: 5100.0    # kg [S-B1]
    lift_xi: 0.05        # - [S-B2]
    bend_y_hz: 11.25     # Hz, first bending, y [S-B1]
    bend_y_mass: 4000.0  # kg [S-B1]
    bend_y_xi: 0.05      # - [S-B2]

hf_path:                 # the high-frequency path: a housing per bearing (docs/model.md S-HF1..S-HF4); off
  enabled: false         # false: the outer rings on the structure itself (every default result bit-identical) [S-HF1]
  m_b1: 80.0             # kg, modal mass of b1's housing (the gear-case wall around the ring) [S-HF1]
  f_b1: 2400.0           # Hz, b1's housing resonance on its support, sqrt(k/m)/2pi: a few kHz [S-HF1]
  m_b2: 110.0            # kg, modal mass of b2's housing [S-HF1]
  f_b2: 3000.0           # Hz, b2's housing resonance; 25 us keeps its Newmark period error at 1.9 % [S-HF1]
  zeta: 0.03             # -, housing damping ratio (0.02-0.05 for bolted steel housings) [S-HF2]

# Virtual accelerometer channels <point>.<axis> (docs/model.md S-P1..S-P3): DOF weights (any DOF of
# model/dofs.py: x1 y1 phi1 x2 y2 phi2 xh yh phih, and xs ys with the shell) or a body point
# {body: shell, offset: m back from the spline end}. A channel whose DOFs the model lacks (the shell's, with
# shell.enabled false) is not recorded. Add a point here: simulate, the nodes, bags, compare and export-uff
# pick it up.
sensor_points:
  head.ax: {xh: 1.0}       # the rotating head mass, as MODEL.md defines the twin's sensor [S-P2]
  head.ay: {yh: 1.0}
  spindle2.ax: {x2: 1.0}
  spindle2.ay: {y2: 1.0}
  spindle1.ax: {x1: 1.0}
  spindle1.ay: {y1: 1.0}
  head.alpha: {phih: 1.0}
  shell.ax: {xs: 1.0}      # the shell at the spline end: where the paper's "cutting head" sensor sat [S-H4]
  shell.ay: {ys: 1.0}
  cutting_arm.ay: {body: shell, offset: 1.2}  # Table 2 "cutting arm y", 1.2 m back on the arm [S-H4]
  housing1.ax: {hx1: 1.0}  # the shell over b1 / b2 on its housing (only with hf_path.enabled) [S-HF4]
  housing1.ay: {hy1: 1.0}
  housing2.ax: {hx2: 1.0}
  housing2.ay: {hy2: 1.0}
