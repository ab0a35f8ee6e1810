# The machine's state as its controller reports it (docs/sync.md), on `/machine/state`: from a bag of the
# machine's topics, a PLC log export (CSV or Parquet) or the OPC UA bridge. A quantity the source does not
# provide is NaN (rock_class: ""). header.stamp is the source's timestamp of the sample.
std_msgs/Header header
float64 head_speed_rpm             # r/min, cutting-head speed
float64 motor_power_kw             # kW, cutting-motor electrical power
float64 motor_current_a            # A, cutting-motor current
float64 swing_m_per_min            # m/min, swing (transverse feed) speed
float64 boom_swing_rad             # rad, boom (cantilever) swing angle, + to the left seen from the operator
float64 boom_lift_rad              # rad, boom lift angle, + up
float64 rock_f                     # -, operator-entered Protodyakonov f (NaN if a class only)
string rock_class                  # operator-entered rock class label, e.g. "medium-hard" ("" if none)
string source                      # "bag", "csv", "parquet", "opcua", "emulator"
uint64 sequence                    # sample counter of the source (gaps are counted as lost samples)
