"""roadheader_twin: digital twin of the XTR260 roadheader cutting-head rotor (Zhang et al., Actuators 2022).

The physics core (`roadheader_twin.core`: dofs, config, model, blocks, channels, sensor, simulate) imports nothing
of the package but itself and `errors`; `analysis`, `io`, `monitor`, `estimation` and `telemetry` build on it and
import no ROS either; `roadheader_twin.ros` holds the thin node adapters. The model is the one in
docs/spec/MODEL.md; its E-/A- tags are quoted where they apply.
"""

__version__ = "0.1.0"
