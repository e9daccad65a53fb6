// An action server that runs one goal at a time on a worker thread of its own (never a ROS
// callback thread): a goal that comes while one runs is rejected, a cancel of the running goal
// raises the flag the worker polls, and the outcome is set from what the worker returns:
// succeeded, else canceled when the client cancelled, else aborted. Feedback goes to the
// running goal only (a late one, after the goal ended, is dropped). A validator, when set,
// checks each goal first: a bad one is rejected with its reason and never reaches the worker.
#pragma once

#include <actionlib/server/action_server.h>
#include <ros/ros.h>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace erfinv_stage {

template <class Action>
class SingleGoalServer {
  using Server = actionlib::ActionServer<Action>;
  using GoalHandle = typename Server::GoalHandle;

 public:
  using Goal = typename Server::Goal;
  using Result = typename Server::Result;
  using Feedback = typename Server::Feedback;
  // Runs a goal: fills `result` and `text` (the goal status text) and returns success.
  using Run = std::function<bool(const Goal& goal, Result& result, std::string& text)>;
  // The result of a goal rejected because one is running, with the reason.
  using Rejected = std::function<Result(const std::string& reason)>;
  // Empty when the goal may run, else why not (the rejection's text). Must not throw.
  using Validate = std::function<std::string(const Goal& goal)>;

  SingleGoalServer() = default;
  SingleGoalServer(const SingleGoalServer&) = delete;
  SingleGoalServer& operator=(const SingleGoalServer&) = delete;

  // Advertises `name` under `nh` and starts serving; `busy_reason` is the rejection's text.
  // Call once.
  void start(ros::NodeHandle& nh, const std::string& name, Run run, Rejected rejected,
             std::string busy_reason = "rejected: a goal is already running (one at a time)") {
    run_ = std::move(run);
    rejected_ = std::move(rejected);
    busy_reason_ = std::move(busy_reason);
    server_ = std::make_unique<Server>(
        nh, name, [this](GoalHandle gh) { on_goal(gh); }, [this](GoalHandle gh) { on_cancel(gh); },
        false);
    server_->start();
  }
  // Call before start().
  void set_validator(Validate validate) { validate_ = std::move(validate); }
  // Waits for the running goal to end (the worker sees stopping()). Declare it after what the
  // worker uses, so that it goes first.
  ~SingleGoalServer() {
    shutting_down_ = true;
    if (worker_.joinable()) worker_.join();
  }

  // The worker should give up: its goal was cancelled, the server is going, or ROS is.
  bool stopping() const { return cancel_requested_ || shutting_down_ || !ros::ok(); }
  bool cancel_requested() const { return cancel_requested_; }

  void publish_feedback(const Feedback& feedback) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (current_) current_->publishFeedback(feedback);
  }

 private:
  void on_goal(GoalHandle gh) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (current_) {
      ROS_WARN_STREAM(busy_reason_);
      gh.setRejected(rejected_(busy_reason_), busy_reason_);
      return;
    }
    if (validate_) {
      const std::string bad = validate_(*gh.getGoal());
      if (!bad.empty()) {
        ROS_WARN_STREAM("goal rejected: " << bad);
        gh.setRejected(rejected_(bad), bad);
        return;
      }
    }
    if (worker_.joinable()) worker_.join();
    cancel_requested_ = false;
    current_ = gh;
    gh.setAccepted();
    worker_ = std::thread([this, gh] { work(gh); });
  }

  void on_cancel(GoalHandle gh) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (current_ && gh == *current_) cancel_requested_ = true;
  }

  void work(GoalHandle gh) {
    Result result;
    std::string text;
    bool ok = false;
    try {
      ok = run_(*gh.getGoal(), result, text);
    } catch (const std::exception& e) {  // `run` reports its own failures; this is a last resort
      text = e.what();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (ok)
      gh.setSucceeded(result, text);
    else if (cancel_requested_)
      gh.setCanceled(result, text);
    else
      gh.setAborted(result, text);
    current_.reset();
  }

  Run run_;
  Rejected rejected_;
  Validate validate_;
  std::string busy_reason_;
  std::mutex mutex_;
  std::optional<GoalHandle> current_;
  std::atomic<bool> cancel_requested_{false}, shutting_down_{false};
  std::thread worker_;
  std::unique_ptr<Server> server_;  // last: its callbacks use the members above
};

}  // namespace erfinv_stage
