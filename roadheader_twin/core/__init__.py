"""The physics core of the twin: no ROS, no I/O formats, no analysis.

Layers, bottom up (a module imports only from the layers below it):

1. `dofs`: the DOF vector of eq 22 and where every force acts;
2. `config`: the validated, frozen configuration (config/*.yaml, `--set`); `blocks`: the data blocks the
   stages exchange (load, state and sensor blocks);
3. `model`: loads, bearings, rotor, Newmark-beta kernel, equilibrium, modes, operating point and scenarios;
4. `channels`, `antialias`, `sensor`, `records`: the measurement channels and the virtual accelerometers (with
   their anti-alias filter);
5. `simulate`: the offline driver over the same stepping objects the ROS nodes run.

Besides each other the core imports only `roadheader_twin.errors` (test/test_imports.py checks both rules).

`roadheader_twin.analysis`, `io`, `sweep`, `calibrate`, `monitor` and `ros` build on it.
"""
