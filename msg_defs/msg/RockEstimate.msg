# The rock strength estimated from the machine's vibration (docs/estimation.md), on `rock_estimate`.
std_msgs/Header header             # stamp: sim (or machine) time of the last sample used
float64 rock_f                     # -, posterior mean of the Protodyakonov f
float64 rock_f_std                 # -, posterior standard deviation
string[] class_labels              # rock classes, e.g. "soft", "medium", "hard", "very hard"
float64[] class_f_edges            # - , len(class_labels) + 1 ascending f edges of the classes
float64[] class_probability        # posterior probability of each class (sums to 1)
