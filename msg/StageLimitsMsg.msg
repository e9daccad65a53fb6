# Limits of the stage. 0 for v_max, a_max or j_max means "no limit".
float64 travel_min    # mm
float64 travel_max    # mm
float64 v_max         # mm/s
float64 a_max         # mm/s^2
float64 j_max         # mm/s^3
float64 v_min         # mm/s, the lowest speed allowed during the exposure (0: no limit)
