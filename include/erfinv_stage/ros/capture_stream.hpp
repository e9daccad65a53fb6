// What the stage driver sends while a capture move still plays, built from the executor's
// played edges and the mock's ground truth read a piece at a time (EdgeLog, MotionResampler):
//  - at plan time exposure end + trigger latency (mock's) + early_exposure_margin, once the
//    played edges fix the executed motion to the exposure end: ~exposure (as the final one),
//    ~psf (the executed PSF over the actual trigger window, as the final one) and, mock only,
//    ~exposed_ground_truth (the simulated carriage so far, its window shifted by the latency);
//  - at plan time exposure end + early_motion_margin: ~exposed_executed, the final ~executed's
//    samples up to the first one at or past that time (same header, spec and exposure fields;
//    t_final: its last sample);
//  - mock only, every truth_slice_period: ~ground_truth_slice, the final ~ground_truth's t and x
//    since the last slice, each as soon as it is known (v and a empty; the first sample repeats
//    the last of the previous slice), with the PLANNED
//    trigger window + latency; the last one at the move's end (last_slice).
// Nothing early for pulse_train jobs (their frame pulses follow the exposure), for an executor
// that cannot tell its played edges (HAL's servo stream), or once a stop ramp played before the
// exposure ended (void): the move's end sends them, as before. Runs on the driver's worker.
#pragma once

#include <erfinv_stage/ExposureEvent.h>
#include <erfinv_stage/PSF.h>
#include <erfinv_stage/StageTrajectory.h>
#include <ros/node_handle.h>
#include <ros/publisher.h>
#include <ros/time.h>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "erfinv_stage/ros/stage_driver_params.hpp"
#include "erfinv_stage/timing/capture_job.hpp"
#include "erfinv_stage/timing/executed_motion.hpp"
#include "erfinv_stage/timing/motion_executor.hpp"
#include "erfinv_stage/timing/motion_resampler.hpp"
#include "erfinv_stage/timing/played_edges.hpp"

namespace erfinv_stage {

struct CaptureStreamMessages {
  std::optional<StageTrajectory> exposed_ground_truth;  // mock; with the exposure
  std::optional<PSF> psf;                               // with the exposure (when it could be built)
  std::optional<ExposureEvent> exposure;
  std::optional<StageTrajectory> exposed_executed;
  std::optional<StageTrajectory> ground_truth_slice;    // mock
  std::string warning;  // the stream gave up now (a message could not be built): why
};

class CaptureStream;

// The mid-move topics of the stage driver (private): ~exposed_executed and, mock only,
// ~exposed_ground_truth and ~ground_truth_slice; ~exposure and ~psf are the driver's own.
class CaptureStreamTopics {
 public:
  CaptureStreamTopics(ros::NodeHandle& pnh, bool mock);
  // In the camera's order: slice, exposed ground truth, PSF, the exposure, the exposed motion.
  void publish(const CaptureStreamMessages& m, const ros::Publisher& psf, const ros::Publisher& exposure) const;
  void publish_slice(const StageTrajectory& slice) const { slice_.publish(slice); }
  // At the move's end, before ~ground_truth: the last slice; returns what to log (the slices'
  // count and cost, or why there is no last one), empty when the stream does not slice.
  std::string publish_last_slice(CaptureStream& stream, const MotionExecutor& executor) const;

 private:
  ros::Publisher exposed_ground_truth_, slice_, exposed_executed_;
};

class CaptureStream {
 public:
  // `goal`: the goal's trajectory (spec, limits, id), kept by the caller; `t_zero`: ROS time of
  // plan time 0; `trigger_latency`: the mock's (0 elsewhere); `mock`: slices and exposed ground
  // truth wanted.
  CaptureStream(std::shared_ptr<const CaptureJob> job, const StageTrajectory& goal,
                const StageDriverParams& params, const PlanClock& clock, const ros::Time& t_zero,
                double trigger_latency, bool mock);

  // One progress report: reads what the executor played since the last call and returns what
  // is due now (a slice once truth_slice_period has passed since the last one). When a message
  // cannot be built (times beyond ros::Time) it gives up (warning): the move's end sends it.
  // `send_slice` set: the slice goes to it at once, not into the result, before the exposure's
  // executed PSF is built in the same poll (~2 ms, which a stream frame would wait for).
  using SendSlice = std::function<void(const StageTrajectory&)>;
  CaptureStreamMessages poll(const ExecutorProgress& progress, const MotionExecutor& executor,
                             const SendSlice& send_slice = {});
  // At the move's end (before ~ground_truth): the rest of the ground truth as the last slice.
  std::optional<StageTrajectory> last_slice(const MotionExecutor& executor);
  // The action's feedback is due (feedback_period since the last).
  bool feedback_due();

  bool exposure_sent() const { return exposure_sent_; }
  bool psf_sent() const { return psf_sent_; }
  bool slicing() const { return truth_ != nullptr; }
  const std::string& stopped_why() const { return gave_up_; }
  // Worker-thread cost of the polls (read, resample, build), for the per-slice figure.
  double poll_seconds() const { return poll_s_; }
  std::size_t polls() const { return polls_; }
  std::size_t slices() const { return slices_; }

 private:
  void give_up(const std::string& why);
  void read_edges(const MotionExecutor& executor);
  bool read_truth(const MotionExecutor& executor);
  std::optional<StageTrajectory> make_slice();
  void early_exposure(CaptureStreamMessages* out);
  void early_motion(CaptureStreamMessages* out);
  ExecutedCapture executed_prefix(std::vector<TrajectoryState> samples) const;

  std::shared_ptr<const CaptureJob> job_;
  const StageTrajectory& goal_;
  const StageDriverParams& p_;
  PlanClock clock_;
  ros::Time t_zero_;
  double latency_;
  bool early_ = true;  // not pulse_train, edges readable
  PlayedEdges played_;
  MotionResampler executed_;
  std::vector<EdgeRecord> edge_buf_;
  std::vector<MotionSample> motion_buf_;
  std::unique_ptr<MotionResampler> truth_;  // mock, not pulse_train
  std::size_t truth_read_ = 0;
  std::chrono::steady_clock::time_point last_slice_{}, last_feedback_{};
  bool exposure_sent_ = false, psf_sent_ = false, motion_sent_ = false;
  std::string gave_up_;
  double poll_s_ = 0;
  std::size_t polls_ = 0, slices_ = 0;
};

}  // namespace erfinv_stage
