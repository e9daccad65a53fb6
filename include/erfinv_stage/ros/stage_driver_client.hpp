// The stage driver's ROS interface as a client uses it: where the carriage is (joint_states),
// a positioning move (stage_driver/move_to), a planned move (stage_driver/execute) and the stop
// (stage_driver/stop). Every wait is bounded and stoppable: `stop()` is polled while waiting,
// and when it holds (or a timeout runs out) the stage is brought to rest before the call
// returns. While it waits for a move it sends stage_driver/heartbeat (std_msgs/Empty, 10 Hz):
// should this client die mid-move, the driver stops the stage after its ~heartbeat_timeout.
// The capture coordinator drives the stage through it; a lab's own client can too.
// Failures throw std::runtime_error saying what did not happen and within which time.
#pragma once

#include <actionlib/client/simple_action_client.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Trigger.h>

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "erfinv_stage/ros/messages.hpp"

namespace erfinv_stage {

// A positioning move the driver stopped for lateness (MoveTo aborted_late), at rest at `position`.
struct PositioningAbortedLate : std::runtime_error {
  PositioningAbortedLate(const std::string& what, double at) : std::runtime_error(what), position(at) {}
  double position;
};

// A planned move the driver ran and reported failed, with its result.
struct MoveFailed : std::runtime_error {
  explicit MoveFailed(ExecuteTrajectoryResultConstPtr r) : std::runtime_error(r->message), result(std::move(r)) {}
  ExecuteTrajectoryResultConstPtr result;
};

class StageDriverClient {
 public:
  using Stop = std::function<bool()>;
  using Feedback = std::function<void(const ExecuteTrajectoryFeedbackConstPtr&)>;

  // `nh`: the namespace holding stage_driver/... and joint_states; `joint`: the carriage's joint.
  StageDriverClient(ros::NodeHandle& nh, const std::string& joint);

  // Where joint_states (or the last positioning move) put the carriage, mm; NaN when unknown.
  double position() const;
  // The carriage is known to be within `tolerance` mm of x.
  bool is_at(double x, double tolerance) const;

  // Moves the carriage from rest to rest at x (mm) at `speed` (0: the driver's positioning
  // speed). The service must come up within `wait_s`, the move end within `timeout_s`.
  // Returns false when `stop` held (the stage was stopped); throws when the service is
  // missing, the move times out (the stage is stopped first) or the driver refuses it; throws
  // PositioningAbortedLate when the driver stopped it for lateness (the caller may try again).
  bool move_to(double x, double speed, double wait_s, double timeout_s, const Stop& stop);

  // Runs a planned move; `feedback` gets the driver's feedback (on a ROS thread, possibly after
  // this returns: capture by value). The action server must come up within `wait_s`, the move
  // end within t_final + `margin_s`. Returns the result, or null when `stop` held (the goal was
  // cancelled: the driver brings the stage to rest). Throws when the server is missing, the move
  // times out (cancelled first) or fails.
  // A failed move throws MoveFailed, which keeps the driver's result (timing.aborted_late: a
  // lateness abort, which the coordinator may retry).
  ExecuteTrajectoryResultConstPtr execute(const StageTrajectory& trajectory, double wait_s,
                                          double margin_s, const Feedback& feedback,
                                          const Stop& stop);

  // Cancels a running move and calls stage_driver/stop (which returns once the stage is at rest).
  void stop();

 private:
  using ActionClient = actionlib::SimpleActionClient<ExecuteTrajectoryAction>;
  void on_joint_state(const sensor_msgs::JointState& js);
  void set_position(double x);
  void beat();  // at most every kHeartbeatPeriod

  std::string joint_;
  ros::Subscriber joint_sub_;
  ros::ServiceClient move_client_, stop_client_;
  ros::Publisher heartbeat_pub_;
  std::chrono::steady_clock::time_point last_beat_{};
  std::unique_ptr<ActionClient> action_;
  mutable std::mutex mutex_;
  double position_mm_;
};

}  // namespace erfinv_stage
