#include "erfinv_stage/imaging/stream_mode.hpp"

#include "erfinv_stage/core/enum_names.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/imaging/capture_renderer.hpp"

namespace erfinv_stage {
namespace {
constexpr EnumName<StreamMode> kStreamModes[] = {{StreamMode::SecondCamera, "second_camera"},
                                                {StreamMode::PulseTrain, "pulse_train"},
                                                {StreamMode::None, "none"}};
}  // namespace

std::string to_string(StreamMode mode) { return name_of(kStreamModes, mode); }
StreamMode stream_mode_from_string(const std::string& name) {
  return value_of(kStreamModes, "stream_mode", name);
}

std::vector<StreamFrameTime> stream_frame_times(StreamMode mode, const CaptureRenderer& capture,
                                                const std::vector<std::pair<double, double>>& pulses,
                                                double trigger_latency, double stream_exposure) {
  std::vector<StreamFrameTime> out;
  switch (mode) {
    case StreamMode::None:
      break;
    case StreamMode::SecondCamera:
      for (const double t : capture.stream_times()) out.push_back({t, t, stream_exposure});
      break;
    case StreamMode::PulseTrain:
      require_finite("trigger latency", trigger_latency);
      for (const auto& [rise, fall] : pulses) {
        require_finite("frame pulse rise", rise);
        if (!(fall > rise)) throw InvalidArgument("frame pulse fall", fall, "must be after its rise " + number(rise) + " s");
        capture.check_views(rise + trigger_latency, fall + trigger_latency);
        const double mid = 0.5 * (rise + fall);
        out.push_back({mid, mid + trigger_latency, fall - rise});
      }
      break;
  }
  return out;
}

}  // namespace erfinv_stage
