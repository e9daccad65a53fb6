# A motion-blur point-spread function. The kernel sums to 1.
uint8 SOURCE_EXPECTED=0   # from the planned trajectory
uint8 SOURCE_EXECUTED=1   # from the executed (ground-truth or encoder) trajectory
uint8 SOURCE_MEASURED=2   # from motion estimated in images

Header header             # stamp: the exposure start
string trajectory_id
uint8 source
bool fallback             # a measured PSF was asked for, but this is the executed (or, without
                          # one, the expected) PSF
string fallback_reason    # why: "consistent with executed motion (F ..., p ...)", or why the
                          # refinement could not run
string[] unobservable     # fit parameters the frames could not determine (held at executed)
float64 px_per_mm
float64 angle_deg         # motion direction in the image; 0 = along +columns
uint32 width
uint32 height
float32[] kernel          # row-major, width * height values
