// The mock camera's stream worker: renders stream frames and hands each to `publish` as soon as
// it is rendered, and keeps per capture how late each was published after its own exposure end
// (ros::Time::now() - (stamp + exposure / 2)), for the capture's log line and diagnostics.
//   publish(batch)        frames due from motion slices (ros/mock_stream_slices.hpp), or the
//                         rest of them from the whole motion: CaptureScene at the batch's x_ref
//                         (kept for the capture), each frame's views checked against the scene;
//                         a batch without frames (the capture's first slice) builds the scene
//                         and renders one frame to drop, ahead of the first due frame (~4 ms);
//   publish_whole(ev, m)  the whole stream from the whole move's motion, as after the move
//                         (CaptureRenderer + stream_frame_times: pulse_train, span move, or no
//                         slices); its views checked before any frame.
// Both throw InvalidArgument when a view leaves the scene (the frames before it are out).
#pragma once

#include <erfinv_stage/ExposureEvent.h>
#include <erfinv_stage/StageTrajectory.h>
#include <std_msgs/Header.h>

#include <opencv2/core.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "erfinv_stage/imaging/capture_scene.hpp"
#include "erfinv_stage/ros/mock_camera_params.hpp"
#include "erfinv_stage/ros/mock_capture_jobs.hpp"
#include "erfinv_stage/ros/mock_stream_slices.hpp"
#include "erfinv_stage/timing/lateness_stats.hpp"

namespace erfinv_stage {

// One job of the stream worker: frames due from slices, or the capture's whole motion.
struct MockStreamJob {
  std::optional<StreamBatch> batch;
  std::optional<MockCaptureJob> whole;  // the event and the whole move's motion
  StreamRest rest;                      // what the slices left for the whole motion
};

class MockStreamRenderer {
 public:
  using Publish = std::function<void(const cv::Mat& frame, const std_msgs::Header& header)>;
  static constexpr double kTargetUs = 5000;  // a frame's publishing deadline after its exposure end

  // `p` outlives the renderer. The header's frame_id: tracking_frame_id (second_camera) or frame_id.
  explicit MockStreamRenderer(const MockCameraParams& p);

  // Returns batch.complete: the stream of the capture is out.
  bool publish(const StreamBatch& batch, const Publish& publish);
  void publish_whole(const ExposureEvent& ev, const StageTrajectory& motion, const Publish& publish);

  struct Summary {
    std::size_t frames = 0, from_slices = 0;
    LatenessStats late;
    std::string line;  // "<n> stream frames (<k> mid-move) (published - exposure end: p50 ...)"
  };
  // The capture's stream is out: its figures, forgotten.
  Summary finish(const std::string& trajectory_id);

 private:
  struct Capture {
    std::string id;
    std::size_t frames = 0, from_slices = 0;
    std::vector<std::int64_t> late_ns;
    double render_s = 0;  // time spent rendering and publishing
    std::optional<CaptureScene> scene;
  };
  Capture& capture(const std::string& id);
  void emit(const cv::Mat& frame, const ros::Time& stamp, const ros::Time& exposure_end,
            const Publish& publish);

  const MockCameraParams& p_;
  std_msgs::Header header_;
  Capture current_;  // one capture's stream at a time (a new id starts afresh)
  cv::Mat frame_;    // one buffer for every frame
};

}  // namespace erfinv_stage
