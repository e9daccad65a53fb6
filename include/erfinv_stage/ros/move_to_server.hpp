// The stage driver's ~move_to service (erfinv_stage/MoveTo): a PositioningJob to `position` (at
// `speed`, 0: ~positioning_speed; ~positioning_accel; no trigger). Refused (nothing moves) while
// a move runs, when disabled, off the travel, or lasting beyond ~max_move_duration. It returns
// when the carriage is at rest; ~stop ends it early (success false). Served on a callback thread
// of its own (callback_thread.hpp): it blocks until rest, and the driver nodelet's queue runs on.
#pragma once

#include <erfinv_stage/MoveTo.h>
#include <ros/ros.h>

#include <functional>
#include <string>

#include "erfinv_stage/ros/callback_thread.hpp"
#include "erfinv_stage/ros/stage_driver_params.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"

namespace erfinv_stage {

class MoveToServer {
 public:
  using Log = std::function<void(const std::string&)>;
  // `driver` and `params` must outlive this.
  MoveToServer(const ros::NodeHandle& pnh, StageDriver& driver, const StageDriverParams& params,
               Log info, Log warn);
  ~MoveToServer() { srv_.shutdown(); }

 private:
  bool on_move_to(MoveTo::Request& req, MoveTo::Response& res);

  StageDriver& driver_;
  const StageDriverParams& p_;
  Log info_, warn_;
  CallbackThread thread_;
  ros::ServiceServer srv_;
};

}  // namespace erfinv_stage
