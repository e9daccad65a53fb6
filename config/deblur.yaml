# The deblur nodelet (erfinv_stage/DeblurNodelet, private namespace ~): Richardson-Lucy on every
# exposure (camera/image_raw) with the PSF (psf, remap to motion_estimator/psf or planner/psf)
# of the same stamp. Publishes deblur/image_restored. dynamic_reconfigure: iterations, boundary,
# damping, accelerate. Every key is checked at start-up.

iterations: 30            # 1 .. 2000
boundary: symmetric       # zero (scikit-image) | symmetric | periodic | taper
damping: 0.0              # deconvlucy's DAMPAR in image units, 0 .. 1 (0: off)
accelerate: false         # Biggs-Andrews vector acceleration
init: constant            # constant (0.5, as scikit-image) | observed
threads: 0                # 0 .. 256; 0: OpenCV's default
queue_policy: queue       # when busy: queue the new image, or drop it (with a warning)
queue_size: 2             # images waiting at most (queue policy), 1 .. 100
sync_queue_size: 10       # message_filters queue for matching image and PSF
output_encoding: input    # input: the image's encoding; float: 32FC1
