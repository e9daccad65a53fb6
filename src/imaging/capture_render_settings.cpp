#include "erfinv_stage/imaging/capture_render_settings.hpp"

#include "erfinv_stage/core/enum_names.hpp"
#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {

constexpr EnumName<RenderMode> kRenderModes[] = {{RenderMode::Fast, "fast"},
                                                {RenderMode::Reference, "reference"}};
constexpr EnumName<StreamSpan> kStreamSpans[] = {{StreamSpan::Window, "window"},
                                                {StreamSpan::Move, "move"}};

}  // namespace

std::string to_string(RenderMode mode) { return name_of(kRenderModes, mode); }
RenderMode render_mode_from_string(const std::string& name) {
  return value_of(kRenderModes, "render_mode", name);
}
std::string to_string(StreamSpan span) { return name_of(kStreamSpans, span); }
StreamSpan stream_span_from_string(const std::string& name) {
  return value_of(kStreamSpans, "stream_span", name);
}

void CaptureRenderSettings::validate() const {
  camera.validate();
  require_finite("scene_center_x", scene_center_x);
  noise.validate();
  stream_noise.validate();
  require_in_range("reference_max_step_px", reference_max_step_px, 1e-4, 1.0);
  require_in_range("stream_rate", stream_rate, 0.1, 10000.0);
  require_in_range("stream_exposure", stream_exposure, 0.0, 1.0);
  if (stream_exposure > 1.0 / stream_rate)
    throw InvalidArgument("stream_exposure", stream_exposure,
                          "must be <= 1 / stream_rate = " + number(1.0 / stream_rate) + " s");
  require_in_range("stream_margin", stream_margin, 0.0, 100.0);
  if (tracking) tracking->validate();
}

}  // namespace erfinv_stage
