# How long each phase of one capture took, ms, all from ROS time (ros::Time::now() in the
# coordinator, the clock the stage driver maps its CLOCK_MONOTONIC edges onto: the exposure's
# start and end stamps). NaN: the capture failed before the phase. The phases are the
# coordinator's own calls and waits, in the order it runs them; the image may arrive while the
# move is still running (a real camera), so they need not add up to exposure_end_to_restored.
float64 plan              # planner/plan service calls (every attempt)
float64 positioning       # stage_driver/move_to to the plan's x0 (every attempt; 0: already there)
float64 move              # stage_driver/execute, goal sent -> result (every attempt)
float64 move_after_exposure  # exposure end -> the move's result (the exit; with the stage driver's
                             # mid-move exposure event mostly after ~restored, which need not wait for it)
float64 image             # exposure end -> the exposure's image received (its callback)
float64 estimate          # waiting for the executed PSF (stage_driver/psf, or the move's result) and the
                          # refined PSF on motion_estimator/psf (0: refinement not asked and the PSF in)
float64 deblur            # Richardson-Lucy with the PSF used (and its score)
float64 publish           # ~restored published
float64 compare           # after ~restored: RL with the other PSFs (planned, executed), the scores, ~restored_expected
float64 save              # the goal's save_dir images written (0: no save_dir)
float64 exposure_end_to_restored  # exposure end -> ~restored published: the latency a lab sees
float64 exposure_end_to_compare   # exposure end -> the compare phase began; ~restored goes out first,
                                  # so it is >= exposure_end_to_restored (the same clock, one thread)
