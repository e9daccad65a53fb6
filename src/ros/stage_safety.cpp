#include "erfinv_stage/ros/stage_safety.hpp"

#include <chrono>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {
constexpr double kRestTimeout = 30.0;  // s: a stop ramp from any speed ends well within this

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

StageSafety::StageSafety(const ros::NodeHandle& pnh, StageDriver& driver, double travel_min,
                         double travel_max, const EStopConfig& estop, Log warn,
                         std::function<bool()> hal_estop)
    : driver_(driver), travel_min_(travel_min), travel_max_(travel_max), warn_(std::move(warn)) {
  ros::NodeHandle nh = thread_.handle(pnh);
  if (estop.source == "gpiod") {
    estop_input_ = open_gpiod_estop(estop.chip, static_cast<unsigned>(estop.offset),
                                    estop.active_low, estop.consumer);
  } else if (estop.source == "hal") {
    if (!hal_estop) throw BackendError("estop/source hal: the HAL backend gave no e-stop pin");
    estop_input_ = std::make_unique<ReadEStop>("HAL pin estop", std::move(hal_estop));
  } else if (estop.source == "mock") {
    auto button = std::make_unique<SettableEStop>("simulated e-stop (~mock/estop)");
    simulated_ = button.get();
    estop_input_ = std::move(button);
    mock_estop_sub_ = nh.subscribe<std_msgs::Bool>(
        "mock/estop", 10, [this](const std_msgs::Bool::ConstPtr& m) { simulated_->set(m->data); });
  }
  if (estop_input_) monitor_ = std::make_unique<EStopMonitor>(*estop_input_, driver_, estop.poll_period, warn_);
  stop_srv_ = nh.advertiseService("stop", &StageSafety::on_stop, this);
  disable_srv_ = nh.advertiseService("disable", &StageSafety::on_disable, this);
  enable_srv_ = nh.advertiseService("enable", &StageSafety::on_enable, this);
  reset_srv_ = nh.advertiseService("reset", &StageSafety::on_reset, this);
  assert_srv_ = nh.advertiseService("assert_position", &StageSafety::on_assert, this);
  heartbeat_sub_ = nh.subscribe<std_msgs::Empty>(
      "heartbeat", 10, [this](const std_msgs::Empty::ConstPtr&) { driver_.heartbeat(); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
}

StageSafety::~StageSafety() {
  heartbeat_sub_.shutdown();
  mock_estop_sub_.shutdown();
  for (ros::ServiceServer* s : {&stop_srv_, &disable_srv_, &enable_srv_, &reset_srv_, &assert_srv_})
    s->shutdown();
}

bool StageSafety::stop_and_wait(const std::string& reason, std_srvs::Trigger::Response& res,
                                bool* moved) {
  *moved = driver_.stop(reason);
  if (*moved && !driver_.wait_idle(kRestTimeout)) {
    res.success = false;
    res.message = reason + " requested, but the stage did not report rest within " +
                  number(kRestTimeout) + " s";
    return false;
  }
  return true;
}

bool StageSafety::on_stop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const auto t0 = std::chrono::steady_clock::now();
  bool moved = false;
  if (!stop_and_wait("stop service", res, &moved)) return true;
  res.success = true;
  res.message = (moved ? "stopped at " : "at rest at ") + number(driver_.position()) + " mm" +
                (moved ? " (at rest " + number(since(t0)) + " s after the request)" : "");
  return true;
}

bool StageSafety::on_disable(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  bool moved = false;
  if (!stop_and_wait("disable service", res, &moved)) return true;
  try {
    // A job submitted between the rest and this call makes set_enabled refuse: say so.
    res.success = driver_.set_enabled(false);
    res.message = res.success ? std::string(moved ? "stopped at " : "at rest at ") +
                                    number(driver_.position()) + " mm; drive disabled"
                              : "a new move started meanwhile; call ~disable again";
  } catch (const std::exception& e) {
    res.success = false;
    res.message = e.what();
  }
  return true;
}

bool StageSafety::on_enable(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  try {
    res.success = driver_.set_enabled(true);
    res.message = "drive enabled";
    if (driver_.estop_latched()) res.message += "; the e-stop is latched: call ~reset before moving";
    if (!driver_.position_known())
      res.message += "; the position is unknown: home and call ~assert_position before moving";
  } catch (const std::exception& e) {
    res.success = false;
    res.message = e.what();
  }
  return true;
}

bool StageSafety::on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (!driver_.estop_latched()) {
    res.success = true;
    res.message = "the e-stop is not latched";
    return true;
  }
  const std::string was = driver_.estop_reason();
  const std::string refused = monitor_ ? monitor_->reset() : std::string();
  if (!monitor_) driver_.reset_estop();
  res.success = refused.empty();
  res.message = res.success ? "e-stop reset (it was: " + was + ")" : refused;
  if (res.success && warn_) warn_(res.message);
  return true;
}

bool StageSafety::on_assert(AssertPosition::Request& req, AssertPosition::Response& res) {
  res.position = driver_.position();
  try {
    require_in_range("position", req.position, travel_min_, travel_max_);
    res.success = driver_.assert_position(req.position);
    res.position = driver_.position();
    res.message = res.success ? "position asserted: " + number(res.position) + " mm"
                              : "busy: a move runs; stop it first";
  } catch (const std::exception& e) {
    res.success = false;
    res.message = e.what();
  }
  if (res.success && warn_) warn_(res.message);
  return true;
}

}  // namespace erfinv_stage
