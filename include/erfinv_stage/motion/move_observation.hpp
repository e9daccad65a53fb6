// One commanded move watched through the camera's short-exposure stream, as the motion
// estimator nodelet runs it: which frames belong to the move, when the estimate is due, and the
// estimate with the PSF to deblur with. ROS-free; the caller gives the times on two clocks:
//   plan time  s on the commanded plan's time base (t = 0 at the commanded message's stamp): the
//              frames' stamps, the exposure, "now" (ROS time, possibly simulated);
//   wall time  s on any monotonic clock: how long the stream has been quiet.
// The estimate is due
//   early, while the move still runs, once the exposure, a model of the executed motion covering
//   the stream window (the exposure end + stream_margin), the executed PSF and either the
//   camera's exposure echo (then 50 ms without a frame: its last frames may still be queued)
//   or a frame stamped past the window end are in (the stage driver's
//   mid-move messages: stage_driver/exposed_executed, ~psf);
//   else (no early messages: old bags, backends that send them at the end) once the move has
//   ended (plan time) and the stream has been quiet for settle_time after a frame past the
//   exposure end (or after the camera's exposure echo), or has been quiet for max_wait whatever
//   came.
#pragma once

#include <opencv2/core.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/exposure_window.hpp"
#include "erfinv_stage/motion/image_to_stage.hpp"
#include "erfinv_stage/motion/motion_estimate.hpp"
#include "erfinv_stage/motion/motion_sequence.hpp"
#include "erfinv_stage/motion/translation_tracker.hpp"

namespace erfinv_stage {

struct MoveObservationOptions {
  TrackerOptions tracker;
  MotionEstimateOptions estimate;
  StreamGeometry geometry;  // tracking: the stream's camera; capture: the PSF's
  double frame_time_offset = 0;  // s added to each frame's stamp (e.g. half its exposure)
  double settle_time = 0.3;      // s without frames before the estimate
  double stream_margin = 0.05;   // s: the stream window ends this long after the exposure end
  // The early rule (see above). false: the move's end and the quiet stream only (pulse_train:
  // its frames are the capture camera's pulses over the move, not a window, and its driver
  // sends everything at the move's end).
  bool early_estimate = true;
  double max_wait = 10.0;        // s without frames after the move's end: estimate with what is there
  // Throws InvalidArgument naming the option and the bound (the tracker options included).
  void validate() const;
};

// The commanded move as the estimator knows it: the plan rebuilt from its message, or why it
// could not be, with the move's end from the message's samples.
struct CommandedMove {
  std::optional<CapturePlan> plan;
  std::string plan_error;  // why there is no plan
  double t_final = 0;      // s, plan time of the move's end (the plan's own when there is one)
  double x_eps = 0;        // mm, the exposure centre: the PSF centre
};

// What one observation gives.
struct MoveResult {
  bool has_exposure = false;     // false: no exposure came for the move, nothing was estimated
  ExposureWindow window;         // plan time
  MotionEstimate estimate;       // InvalidInput when there is no plan
  std::optional<PsfChoice> psf;  // measured, or the executed (else expected) one as fallback;
                                 // none without a plan
};

class MoveObservation {
 public:
  // Throws InvalidArgument for bad options.
  MoveObservation(CommandedMove move, const MoveObservationOptions& options, double wall_now);

  const CommandedMove& move() const { return move_; }
  const std::vector<TrackedFrame>& frames() const { return sequence_.frames(); }
  int frames_off_move() const { return frames_off_move_; }
  bool has_exposure() const { return exposure_.has_value(); }

  // A frame stamped `t` (plan time, before frame_time_offset). An empty image (one that could not
  // be read) is recorded as a lost frame. Returns false, recording nothing, for a frame outside
  // the move (beyond max_latency before its start or after its end).
  bool add_frame(double t, const cv::Mat& image, double wall_now);
  // The exposure's trigger times (plan time), and the frame pulses the driver played around it
  // (pulse_train: one frame each; 0: a free-running stream). With pulses, the estimate waits for
  // that many frames (or the camera's echo, or max_wait), not for the first frame past the
  // exposure: a frame taking longer than settle_time (a loaded machine) must not cut the rest off.
  void set_exposure(double start, double end, std::size_t frame_pulses = 0);
  // The stage driver's executed PSF: the baseline when the fit is not supported (without it,
  // the expected PSF of the plan).
  void set_executed_psf(Psf psf) { executed_psf_ = std::move(psf); }
  // The stage driver's executed motion (plan time): the model the fit measures deviations from.
  // Without it the plan is the model, and a stretch of late steps (a stall the executed PSF
  // shows) looks like a fault the fit then explains with latency, scale or jumps. The first
  // that comes is the model; a later one is ignored (returns false). `played_so_far`: the
  // motion up to its last sample only (stage_driver/exposed_executed, sent mid-move); beyond
  // it the model is the plan continued from that last sample, so that frames (and the fit's
  // latency search) past it are not held at a standing carriage. Throws InvalidArgument for
  // samples SampledSegment refuses.
  bool set_executed_motion(std::vector<TrajectoryState> samples, bool played_so_far = false);
  bool has_model() const { return executed_motion_.has_value(); }
  // Plan time up to which the model is the executed motion (+inf: the whole move's).
  double model_end() const { return model_end_; }
  // The camera's exposure echo: it has sent every frame of the capture.
  void camera_done(double wall_now);

  struct Due {
    bool now = false;
    std::string problem;  // what to report with the estimate ("" when all came)
    bool early = false;   // by the early rule (all in), not by the move end and a quiet stream
  };
  Due due(double plan_now, double wall_now);

  // The estimate (`problem`, if any, becomes an Ok estimate's reason) and the PSF choice.
  MoveResult finish(const std::string& problem) const;

 private:
  CommandedMove move_;
  MoveObservationOptions options_;
  MotionSequence sequence_;
  struct Exposure {
    double start, end;
  };
  std::optional<Exposure> exposure_;
  std::optional<Psf> executed_psf_;
  std::optional<Trajectory> executed_motion_;
  double model_end_ = 0;             // plan time; see model_end()
  double last_stamp_ = -HUGE_VAL;    // plan time, the newest frame's stamp
  double frame_period_ = 0;          // s, the last two frames' stamps apart (0: fewer than two)
  double last_frame_;                // wall time of the last frame (or of the start)
  std::optional<double> ended_;      // wall time the move's end was first seen
  bool passed_exposure_ = false;     // a frame after the exposure end came
  std::size_t frame_pulses_ = 0;     // frames announced (set_exposure)
  std::size_t frames_added_ = 0;     // frames recorded for the move
  bool camera_done_ = false;
  int frames_off_move_ = 0;
};

}  // namespace erfinv_stage
