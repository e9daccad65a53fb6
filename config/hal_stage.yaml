# Stage driver, backend hal (erfinv_stage/StageDriverNodelet): the keys of the LinuxCNC HAL
# stream. Loaded after config/stage.yaml and config/str4_stage.yaml (the drive: steps_per_mm,
# pulse widths, DIR setup/hold: the driver sets them on the stepgen at start-up, one source).
# Every key is checked at start-up; a bad value, or a HAL that differs, stops the driver with
# one line naming what is wrong. launch/hal_stage.launch loads it.
backend: hal
hal:
  component: erfinv_stage     # our HAL userspace component's name (halcmd show comp)
  session: ""                 # attach only to `erfinv_hal --session=TAG` (hal_stage.launch hal_session:=TAG); "": any
  streamer: 0                 # streamer.N whose FIFO we write (loadrt streamer cfg=fbbu)
  sampler: 0                  # sampler.N we read back (loadrt sampler cfg=fbssusf)
  stepgen: stepgen.0          # the stepgen the stream drives (hm2_7i96s.0.stepgen.00 on a Mesa card)
  servo_thread: servo         # its period must equal servo_period (checked)
  # estop_signal: erfinv-estop  # HAL signal netted to erfinv_stage.estop at start-up (estop/source: hal); unset: none
  servo_period: 0.001         # s, T: one sample per servo tick; a T^2/8 must stay under the bound
  position_lead_periods: 1.5  # samples lead the plan by this many T (the stepgen's lag; docs/MATH.md §6.1)
  max_interpolation_error_px: 0.05  # bound on a T^2/8 (chord error between samples), px
  px_per_mm: 8.0              # magnification the bound is given in
  lead_time: 0.05             # s of samples queued ahead (a stop acts after them); >= 2 T
  settle_time: 0.1            # s after the last sample for the stepgen to arrive
  connect_timeout: 15.0       # s to wait for HAL at start-up (it may still be loading)
  stall_at_tick: -1           # fault injection for tests: the writer stalls at this tick (-1: never)
  stall_time: 0.3             # s of that stall
  tick_log: ""                # a CSV path: each job's record from HAL, one row per servo tick ("": none)
