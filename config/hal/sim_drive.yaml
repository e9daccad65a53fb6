# The drive for config/hal/sim.hal (loaded after str4_stage.yaml by hal_stage.launch
# hal_config:=sim): the software stepgen on a 20 us base thread makes at most 25 kHz
# (a step every 2 base periods), so the simulated drive has 160 steps/mm (200 x 4 / 5 mm) and a
# 20 kHz top rate (125 mm/s). The pulse timings are rounded up to whole base periods by the
# stepgen (the driver accepts longer: they still keep the drive's minimum).
steps_per_mm: 160.0
max_step_rate: 20000.0
# hal_stage.launch also gives the sim a longer stream lead (hal/lead_time 0.2 s): a POSIX,
# non-realtime writer on a loaded PC needs the margin.
