// What the mock camera renders and how (CaptureRenderer, CaptureScene): the cameras, the noise,
// the stream's rate, exposure and span. Defaults are config/mock_camera.yaml's.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "erfinv_stage/imaging/camera_model.hpp"
#include "erfinv_stage/imaging/noise_model.hpp"
#include "erfinv_stage/imaging/tracking_camera.hpp"

namespace erfinv_stage {

enum class RenderMode { Fast, Reference };
std::string to_string(RenderMode mode);
RenderMode render_mode_from_string(const std::string& name);  // "fast" | "reference"
enum class StreamSpan { Window, Move };
std::string to_string(StreamSpan span);
StreamSpan stream_span_from_string(const std::string& name);  // "window" | "move"

struct CaptureRenderSettings {
  CameraModel camera;
  // true: each capture sees the scene centre at its x_ref; false: the scene is fixed in the
  // world, its centre seen from carriage position scene_center_x (mm).
  bool center_scene_on_exposure = true;
  double scene_center_x = 60.0;
  NoiseModel noise{10000.0, 0.002};        // the long exposure
  NoiseModel stream_noise{2000.0, 0.004};  // each stream frame
  std::uint64_t seed = 1;
  RenderMode render_mode = RenderMode::Fast;
  double reference_max_step_px = 0.02;
  bool stream_enabled = true;
  double stream_rate = 200.0;      // Hz
  double stream_exposure = 0.001;  // s, <= 1 / stream_rate
  StreamSpan stream_span = StreamSpan::Window;
  double stream_margin = 0.05;     // s
  // The stream's own camera (second_camera); none: the capture camera's frames (pulse_train).
  std::optional<TrackingCamera> tracking;
  // Throws InvalidArgument naming the setting and the bound.
  void validate() const;
};

}  // namespace erfinv_stage
