"""The inverse twin: cutting loads, bearing forces, bearing life and rock strength estimated from the measured
accelerations (docs/estimation.md). No ROS here; ros/load_estimator.py is the node."""
