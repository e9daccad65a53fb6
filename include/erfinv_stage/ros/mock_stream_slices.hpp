// Which stream frames the mock camera can render mid-move, from the stage driver's motion slices
// (stage_driver/motion_slice: StageTrajectory, header.stamp = ROS time of plan t = 0, the whole
// ground truth's sample grid (t and x: v and a are not read), the first sample of slice n + 1 repeating the last of slice n,
// exposure_start/end = the planned trigger window + trigger latency, spec and trajectory_id set).
//
// Per capture (trajectory id): the slices are joined; the stream grid (CaptureScene's
// stream_grid) comes from the first slice's window, open at the end; frame k is due as soon as the
// samples reach its exposure end, time(k) + stream_exposure / 2, and is handed out once, in
// order (a StreamBatch: the frames with the samples that cover them, which render exactly as the
// same frames from the whole motion). The capture's first slice always gives a batch, maybe
// without frames, so that the worker can build the scene before the first frame is due. The
// stream is complete at the window's last frame.
// The slices are not used (the whole move's motion renders the stream after the move, as
// before) when the mode is not second_camera, the span is not window, the first slice starts
// after the first frame's exposure (the grid would depend on the motion's start), or x_eps or
// the window is missing. A gap, an overlap, or a slice whose stamp, spec or window differs from
// the first's stops them: the frames not handed out yet are rendered from the whole motion, on
// the same grid (close()). No frame is handed out twice. Only the last `capacity` captures are
// kept. Not thread-safe: the caller holds its lock. ROS-free apart from the message types.
#pragma once

#include <erfinv_stage/StageTrajectory.h>

#include <cstddef>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "erfinv_stage/imaging/capture_render_settings.hpp"
#include "erfinv_stage/imaging/capture_scene.hpp"
#include "erfinv_stage/imaging/sampled_motion.hpp"
#include "erfinv_stage/imaging/stream_mode.hpp"

namespace erfinv_stage {

// Frames [begin, end) of `grid`, to render from `motion` (samples on the slices' time base,
// header stamp `stamp`) with the scene at x_ref; `complete`: the last frame of the stream.
struct StreamBatch {
  std::string trajectory_id;
  ros::Time stamp;
  double x_ref = 0;
  StreamGrid grid;
  std::size_t begin = 0, end = 0;
  std::shared_ptr<const SampledMotion> motion;
  bool complete = false;
  bool after_move = false;  // from the whole motion (close())
};

// What close() decides for the whole move's motion.
struct StreamRest {
  bool from_slices = false;  // false: no frame came from slices: render the whole stream as before
  StreamBatch batch;         // from_slices: the frames still to render (maybe none), from the whole
  std::string mismatch;      // non-empty: the whole motion differs from the slices' samples
};

class MockStreamSlices {
 public:
  MockStreamSlices(const CaptureRenderSettings& settings, StreamMode mode, std::size_t capacity = 8);

  // A slice (validated by the caller): the frames it makes due, if any. *stopped (when given)
  // is set to why the slices of this capture stopped being used, the first time they do.
  std::optional<StreamBatch> add_slice(const StageTrajectory& slice, std::string* stopped = nullptr);
  // The whole move's motion: the capture's slices end here. Later slices of it are ignored.
  StreamRest close(const StageTrajectory& whole);
  // A frame of the capture could not be rendered (off the scene): nothing more is handed out.
  void abandon(const std::string& trajectory_id);

  // The frames handed out so far for a capture (0: unknown).
  std::size_t handed_out(const std::string& trajectory_id) const;

 private:
  struct Entry {
    std::string stopped;  // non-empty: slices no longer used (why)
    bool closed = false, abandoned = false;
    ros::Time stamp;
    double x_eps = 0, exposure_start = 0, exposure_end = 0;
    StreamGrid grid;
    std::vector<double> t, x;
    std::size_t next = 0;  // first frame not handed out
  };
  Entry& entry(const std::string& id);
  std::string first_slice(Entry& e, const StageTrajectory& slice) const;
  std::string joins(const Entry& e, const StageTrajectory& slice) const;
  // The samples of `e` around [t0, t1]: the last at or before t0 to the first at or after t1.
  std::shared_ptr<const SampledMotion> covering(const Entry& e, double t0, double t1) const;

  CaptureRenderSettings s_;
  StreamMode mode_;
  std::size_t capacity_;
  std::map<std::string, Entry> entries_;
  std::deque<std::string> order_;  // oldest first
};

}  // namespace erfinv_stage
