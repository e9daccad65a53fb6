#include "erfinv_stage/ros/mock_stream_renderer.hpp"

#include <ros/time.h>

#include <sstream>

#include "erfinv_stage/imaging/capture_renderer.hpp"
#include "erfinv_stage/ros/mock_capture_inputs.hpp"
#include "erfinv_stage/ros/ros_time.hpp"

namespace erfinv_stage {
namespace {

// Adds the time from its construction to `seconds` on every way out.
struct AddElapsed {
  double& seconds;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~AddElapsed() { seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

}  // namespace

MockStreamRenderer::MockStreamRenderer(const MockCameraParams& p) : p_(p) {
  header_.frame_id = p_.settings.tracking ? p_.tracking_frame_id : p_.frame_id;
}

MockStreamRenderer::Capture& MockStreamRenderer::capture(const std::string& id) {
  if (current_.id != id) {
    current_ = Capture{};
    current_.id = id;
  }
  return current_;
}

void MockStreamRenderer::emit(const cv::Mat& frame, const ros::Time& stamp, const ros::Time& end,
                              const Publish& publish) {
  header_.stamp = stamp;
  publish(frame, header_);
  current_.late_ns.push_back((ros::Time::now() - end).toNSec());
  ++current_.frames;
}

bool MockStreamRenderer::publish(const StreamBatch& b, const Publish& publish) {
  Capture& c = capture(b.trajectory_id);
  const AddElapsed timed{c.render_s};
  const double e = p_.settings.stream_exposure;
  if (!c.scene) {
    c.scene.emplace(p_.scene, p_.settings, b.x_ref, b.trajectory_id);
    try {  // a frame at x_ref, dropped: the first due frame then finds the buffers touched
      c.scene->stream_frame(SampledMotion({0.0, 1.0}, {b.x_ref, b.x_ref}), 0, 0.5, e, frame_);
    } catch (const std::exception&) {  // a due frame's view check says why
    }
  }
  if (b.end > b.begin) {
    for (std::size_t k = b.begin; k < b.end && ros::ok(); ++k) {
      const double t = b.grid.time(k);
      c.scene->check_views(*b.motion, t - e / 2, t + e / 2);
      c.scene->stream_frame(*b.motion, k, t, e, frame_);
      emit(frame_, ros_time_at(b.stamp, t, "stream frame time"),
           ros_time_at(b.stamp, t + e / 2, "stream frame exposure end"), publish);
      if (!b.after_move) ++c.from_slices;
    }
  }
  return b.complete;
}

void MockStreamRenderer::publish_whole(const ExposureEvent& ev, const StageTrajectory& tr,
                                       const Publish& publish) {
  Capture& c = capture(ev.trajectory_id);
  const AddElapsed timed{c.render_s};
  const MockCaptureInputs in = mock_capture_inputs(ev, tr);
  const CaptureRenderer capture(p_.scene, p_.settings, SampledMotion(tr.t, tr.x), in.t_begin,
                                in.t_end, tr.spec.x_eps, ev.trajectory_id);
  const std::vector<StreamFrameTime> times = stream_frame_times(
      p_.stream_mode, capture, in.pulses, in.trigger_latency, p_.settings.stream_exposure);
  for (std::size_t k = 0; k < times.size() && ros::ok(); ++k) {
    capture.stream_frame(k, times[k].centre, times[k].exposure, frame_);
    emit(frame_, ros_time_at(tr.header.stamp, times[k].stamp, "stream frame time"),
         ros_time_at(tr.header.stamp, times[k].centre + times[k].exposure / 2, "stream frame exposure end"),
         publish);
  }
}

MockStreamRenderer::Summary MockStreamRenderer::finish(const std::string& id) {
  Capture& c = capture(id);
  Summary s;
  s.frames = c.frames;
  s.from_slices = c.from_slices;
  s.late = lateness_stats(c.late_ns, kTargetUs);
  std::ostringstream line;
  line << c.frames << " stream frames (" << c.from_slices << " mid-move from slices; published - "
       << "exposure end: p50 " << s.late.p50_us * 1e-3 << ", p99 " << s.late.p99_us * 1e-3 << ", max "
       << s.late.max_us * 1e-3 << " ms, " << s.late.over_threshold << " over " << kTargetUs * 1e-3
       << " ms) rendered in " << c.render_s << " s";
  s.line = line.str();
  current_ = Capture{};
  return s;
}

}  // namespace erfinv_stage
