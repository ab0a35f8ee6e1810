"""The machine's data in (docs/sync.md, tags S-T1...S-T6): machine-state samples, PLC log exports, the OPC UA
bridge, the follower that turns telemetry into operating-point requests, LMS recordings as the machine's
accelerations. Core only: nothing here imports ROS (the nodes are ros/machine_*.py)."""
