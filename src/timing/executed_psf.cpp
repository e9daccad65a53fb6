#include "erfinv_stage/timing/executed_psf.hpp"

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf_distance.hpp"

namespace erfinv_stage {

void PsfGeometry::validate() const {
  require_positive("psf px_per_mm", px_per_mm);
  require_in_range("psf angle_deg", angle_deg, -360.0, 360.0);
  require_in_range("psf max_l1", max_l1, 0.0, 2.0);
}

ExecutedPsf executed_psf(const CapturePlan& plan, const ExecutedCapture& executed,
                         const PsfGeometry& geometry) {
  geometry.validate();
  if (!executed.exposed) throw InvalidArgument("executed trigger rise", -1, "the trigger never rose");
  if (!plan.profile) throw InvalidArgument("plan profile", 0, "the plan has no exposure profile");
  ExecutedPsf out;
  out.executed = psf_from_samples(executed.samples, executed.exposure_start, executed.exposure_end,
                                  plan.request.x_eps, geometry.px_per_mm, geometry.angle_deg,
                                  PsfSource::Executed);
  out.planned = psf_from_profile(*plan.profile, geometry.px_per_mm, geometry.angle_deg,
                                 PsfSource::Expected);
  out.l1 = psf_l1_distance(out.executed.kernel, out.planned.kernel);
  out.exceeds = out.l1 > geometry.max_l1;
  return out;
}

}  // namespace erfinv_stage
