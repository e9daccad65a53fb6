# One camera exposure, stamped from the same clock mapping as the steps.
Header header             # stamp: exposure start
string trajectory_id
time start
time end
time mid
float64 x_start           # carriage position at the trigger edges, mm
float64 x_end
time[] frame_starts       # pulse_train: the short frame pulses' actual rises (none otherwise)
time[] frame_ends         # and falls
