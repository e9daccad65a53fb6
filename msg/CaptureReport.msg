# The outcome of one capture: plan -> execute -> image -> refine PSF -> deblur.
bool success
string message            # why it failed, or a short summary
string trajectory_id
string profile
float64 delta
float64 t_final
float64 control_effort
TimingStats timing        # of the last move tried
uint32 attempts           # moves tried: 1, or more when a lateness abort was retried (lateness_retries)
string[] retries          # one per retried move: why it was aborted, with its lateness figures
ExposureEvent exposure
string[] psf_sources      # e.g. expected, measured (fallback: ...)
float64 mse_blurred       # NaN when no latent view is known
float64 mse_restored_expected   # with the planned PSF
float64 mse_restored_executed   # with the executed PSF (the driver's; the baseline)
float64 mse_restored_refined    # with the PSF used (psf_used)
float64 psnr_blurred
float64 psnr_restored_expected
float64 psnr_restored_executed
float64 psnr_restored_refined
string psf_used           # executed | measured | expected (no executed PSF)
string psf_used_reason    # why (the model comparison, or why refinement could not run)
string[] unobservable     # fit parameters the frames could not determine (held at executed)
float64 psf_l1_executed_vs_planned
bool psf_l1_exceeded      # the stage driver's ~psf/max_l1 bound
string[] saved_files
CapturePhaseTimes phase_ms  # how long each phase took, ms (ROS time; exposure end from the stage driver's stamps)
