#include "erfinv_stage/ros/stage_driver_client.hpp"

#include <chrono>
#include <cmath>
#include <future>
#include <stdexcept>
#include <thread>

#include <std_msgs/Empty.h>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/conversions.hpp"

namespace erfinv_stage {
namespace {

std::chrono::steady_clock::time_point in(double seconds) {
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
             std::chrono::duration<double>(seconds));
}

}  // namespace

StageDriverClient::StageDriverClient(ros::NodeHandle& nh, const std::string& joint)
    : joint_(joint), position_mm_(NAN) {
  joint_sub_ = nh.subscribe<sensor_msgs::JointState>(
      "joint_states", 10, [this](const sensor_msgs::JointState::ConstPtr& m) { on_joint_state(*m); });
  move_client_ = nh.serviceClient<MoveTo>("stage_driver/move_to");
  stop_client_ = nh.serviceClient<std_srvs::Trigger>("stage_driver/stop");
  heartbeat_pub_ = nh.advertise<std_msgs::Empty>("stage_driver/heartbeat", 1);
  action_ = std::make_unique<ActionClient>(nh, "stage_driver/execute", false);
}

void StageDriverClient::on_joint_state(const sensor_msgs::JointState& js) {
  for (std::size_t i = 0; i < js.name.size() && i < js.position.size(); ++i)
    if (js.name[i] == joint_) set_position(js.position[i] / kMetresPerMm);
}

void StageDriverClient::beat() {
  constexpr auto kHeartbeatPeriod = std::chrono::milliseconds(100);
  const auto now = std::chrono::steady_clock::now();
  if (now - last_beat_ < kHeartbeatPeriod) return;
  last_beat_ = now;
  heartbeat_pub_.publish(std_msgs::Empty());
}

void StageDriverClient::set_position(double x) {
  std::lock_guard<std::mutex> lock(mutex_);
  position_mm_ = x;
}

double StageDriverClient::position() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return position_mm_;
}

bool StageDriverClient::is_at(double x, double tolerance) const {
  const double here = position();
  return std::isfinite(here) && std::fabs(here - x) <= tolerance;
}

bool StageDriverClient::move_to(double x, double speed, double wait_s, double timeout_s,
                                const Stop& stop) {
  const double here = position();
  const std::string from =
      std::isfinite(here) ? number(here) + " mm" : std::string("unknown (no joint_states)");
  if (!move_client_.waitForExistence(ros::Duration(wait_s)))
    throw std::runtime_error("the carriage is at " + from + ", the move goes to " + number(x) +
                             " mm, and service " + move_client_.getService() +
                             " is not available within " + number(wait_s) + " s");
  // The call runs aside so that a stop can end the move meanwhile.
  auto call = std::make_shared<MoveTo>();
  call->request.position = x;
  call->request.speed = speed;
  ros::ServiceClient client = move_client_;
  auto done = std::async(std::launch::async, [client, call]() mutable { return client.call(*call); });
  const auto deadline = in(timeout_s);
  while (done.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
    beat();
    const bool stopped = stop();
    if (stopped || std::chrono::steady_clock::now() > deadline) {
      this->stop();  // returns when the carriage is at rest
      done.wait();
      if (stopped) return false;
      throw std::runtime_error("the move to " + number(x) + " mm did not end within " +
                               number(timeout_s) + " s; the stage was stopped");
    }
  }
  if (!done.get()) throw std::runtime_error("the call to " + move_client_.getService() + " failed");
  if (!call->response.success) {
    const std::string what = "the move to " + number(x) + " mm from " + from + ": " + call->response.message;
    if (call->response.aborted_late) {
      set_position(call->response.final_position);
      throw PositioningAbortedLate(what, call->response.final_position);
    }
    throw std::runtime_error(what);
  }
  set_position(call->response.final_position);
  return true;
}

ExecuteTrajectoryResultConstPtr StageDriverClient::execute(const StageTrajectory& trajectory,
                                                           double wait_s, double margin_s,
                                                           const Feedback& feedback,
                                                           const Stop& stop) {
  if (!action_->waitForServer(ros::Duration(wait_s)))
    throw std::runtime_error("action stage_driver/execute not available within " +
                             number(wait_s) + " s");
  ExecuteTrajectoryGoal goal;
  goal.trajectory = trajectory;
  action_->sendGoal(goal, ActionClient::SimpleDoneCallback(), ActionClient::SimpleActiveCallback(),
                    feedback);
  const auto deadline = in(trajectory.t_final + margin_s);
  while (!action_->getState().isDone()) {
    beat();
    const bool stopped = stop();
    if (stopped || std::chrono::steady_clock::now() > deadline) {
      action_->cancelGoal();  // the driver brings the stage to rest within its limits
      action_->waitForResult(ros::Duration(margin_s));
      if (stopped) return nullptr;
      throw std::runtime_error("the stage did not finish within t_f + " + number(margin_s) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto result = action_->getResult();
  if (!result) throw std::runtime_error("no result");
  set_position(result->final_position);  // where it ended, a stop ramp included
  if (!result->success) throw MoveFailed(result);
  return result;
}

void StageDriverClient::stop() {
  if (!action_->getState().isDone()) action_->cancelGoal();
  std_srvs::Trigger srv;
  if (stop_client_.exists()) stop_client_.call(srv);
}

}  // namespace erfinv_stage
