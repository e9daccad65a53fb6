# The planner's defaults (erfinv_stage/PlannerNodelet, private namespace ~).
# A planner/plan request falls back to these where it leaves a field 0 / empty (rule in
# srv/PlanCapture.srv and README of the nodelet, src/nodelets/planner_nodelet.cpp).
# Every key is checked at start-up; a bad value stops the nodelet naming key, value and bound.
# Units: mm, s, mm/s (docs/MATH.md §1). Defaults: the paper's Table I at v_e = 50 mm/s.

# Exposure profile: linear | parabolic | erfinv | dwell | uniform | gaussian | parabolic_rtd |
# optimal (the RTD optimised for the stage limits and the scene, design_* below) | recommend
# (the candidate with the lowest predicted restoration error; the service's message says which
# and why) (dynamic_reconfigure: profile).
profile: erfinv

# Geometry of the move, mm and s: start x0, end xf (x0 < xf, both within the stage travel),
# window centre x_eps (x0 + gamma <= x_eps <= xf - gamma), start time t0 >= 0.
x0: 0.0
xf: 120.0
x_eps: 60.0
t0: 0.0

# Exposure duration tau, s, in [0.001, 10] (dynamic_reconfigure: tau).
tau: 0.5
# Window half-length gamma, mm, in [0.01, 60] (dynamic_reconfigure: gamma).
gamma: 3.0
# Entry speed v_e, mm/s, in [0, 2000] (dynamic_reconfigure: entry_speed). erfinv needs
# v_e > 2 gamma / tau (12 mm/s here); profile optimal may enter slower (the fastest it may
# use). 0: use delta instead.
entry_speed: 50.0
# Gaussian RTD sigma delta, mm (>= 0; 0: solved from entry_speed).
delta: 0.0
# true: the paper's instant start at v_e (not executable; for comparing with its tables).
paper_timing: false

# Image scale for the expected PSF, px/mm (> 0): the magnification, focal length in px over the
# working distance. 8 px/mm gives docs/MATH.md §14's reference PSF (erfinv peak 0.03433).
px_per_mm: 8.0
# Motion direction in the image, degrees, in [-360, 360]; 0 = along +columns (1 x N kernel).
angle_deg: 0.0

# Sampling interval of the published trajectory (t, x, v, a) and path, s, in [1e-5, 0.1].
sample_dt: 0.001

# Plan the defaults above at start-up and publish them on the latched topics (the defaults are
# always planned at start-up as a check; a default that does not plan stops the nodelet).
publish_on_start: true

# rviz markers (metres, in frame_stage_base): the tallest RTD bar, the width of the speed-coloured
# line and of the exposure-window segment.
marker_bar_height: 0.02
marker_line_width: 0.0015
marker_window_width: 0.0025

# ---- profile: optimal and profile: recommend (docs/recommendation.md) ----
# What they minimise: the predicted Richardson-Lucy restoration error for this noise and scene.
# Read noise sigma on [0, 1] (eq. 5), in [0, 1].
design_sigma: 0.002
# Shot-noise intensity lambda of eq. 5, photo-electrons at full scale (>= 0; 0: none).
design_lambda: 0.0
# Richardson-Lucy iterations the restoration will run, in [1, 10000].
design_iterations: 30
# RL boundary the restoration will use: symmetric | zero | periodic | taper.
design_boundary: symmetric
# Error model: rl (linearised RL with its border term) | wiener (for comparison).
design_predictor: rl
# The scene: an image file or a directory of images whose power spectrum is fitted at start-up,
# or "prior" (a natural-image spectrum, 1/f^2).
design_scene: prior
# Restored image size, px (0: the scene's size, or 256 with the prior).
design_frame_width: 0
design_frame_height: 0
# recommend's sweep of the entry speed v_e, mm/s (each > 0; []: the request's entry speed only).
design_entry_speeds: []
# Latest end of the move for recommend's and optimal's candidates, s (>= 0; 0: no limit).
design_t_final_max: 0.0
