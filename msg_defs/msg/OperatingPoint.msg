# An operating point of the cutting head (docs/sync.md): a request on `operating_point`, or, on
# `operating_point/applied`, the point the twin applied (or refused) at a block boundary.
# A request: header.stamp is the time it was sent; a field that is NaN keeps its present value.
# An applied event: header.stamp is the sim time of the load block from which the point holds; every field
# is the value in force (no NaN), `accepted` says whether the request was taken and `reason` why not.
std_msgs/Header header
uint64 request_id                  # the requester's number for this request (echoed in the event), 0 if none
float64 speed_rpm                  # r/min, head speed set point (fp6: 55, fp10: 27)
float64 swing_m_per_min            # m/min, swing (transverse feed) speed of the boom
float64 rock_f                     # -, Protodyakonov strength coefficient f (sigma_c ~ 10 f MPa, docs/sync.md)
float64 ramp_s                     # s, ramp time from the present point to this one (0: a step)
string source                      # who asked: "parameter", "topic", "scenario", "telemetry", "condition"
bool accepted                      # event only: true if the point was applied
string reason                      # event only: why a request was refused ("" if accepted)
uint64 first_load_index            # event only: index of the first load sample at (or ramping to) this point
