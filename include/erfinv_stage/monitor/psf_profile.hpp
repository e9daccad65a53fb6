// A PSF kernel as a profile along its motion direction: each tap's share of the exposure laid
// on 1-px bins of the offset from the kernel's centre pixel (the window centre x_eps, psf.hpp),
// positive along the stage's +x as the image sees it (angle_deg). A 1 x N kernel at 0 deg is
// its own row; other angles split a tap between the two bins around its offset (linear), so
// the profile still sums to the kernel's sum.
#pragma once

#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/monitor/monitor_plots.hpp"

namespace erfinv_stage {

// x: offset [px], increasing, one per bin from the lowest to the highest reached; y: share.
// Throws InvalidArgument for an empty kernel, an even width or height (no centre pixel) or a
// non-finite angle.
Curve psf_axis_profile(const Psf& psf);

}  // namespace erfinv_stage
