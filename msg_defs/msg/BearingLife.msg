# Spindle-bearing life from the estimated bearing forces (docs/estimation.md, ISO 281), on `bearing_life`.
std_msgs/Header header             # stamp: sim (or machine) time of the last sample used
string[] bearing                   # "b1", "b2"
float64[] dynamic_load_rating_n    # N, C of each bearing (an assumption, tagged in docs/estimation.md)
float64[] equivalent_load_n        # N, dynamic equivalent load P over the accumulated record
float64[] l10_h                    # h, basic rating life L10 at the present operating point
float64[] damage                   # -, Palmgren-Miner damage accumulated since the start (1 = L10 used up)
float64[] damage_per_cutting_hour  # 1/h, damage rate at the present operating point
float64[] projected_life_h         # h, remaining life at the present rate ((1 - damage) / rate)
float64 cutting_time_h             # h, cutting time accumulated
