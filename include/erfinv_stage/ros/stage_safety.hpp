// The stage driver's safety interface, served on a callback thread of its own (callback_thread.hpp)
// so that nothing the driver nodelet's queue is doing -- a move_to waiting for rest, an action
// goal -- can delay it. Private (~) names:
//   service ~stop             std_srvs/Trigger: the stop ramp now, whatever runs (capture or
//                             move_to); returns at rest with the position
//   service ~disable          std_srvs/Trigger: stop as ~stop, wait for rest, then ENABLE off
//   service ~enable           std_srvs/Trigger: ENABLE on
//   service ~reset            std_srvs/Trigger: clears a latched e-stop (refused while the input
//                             is still active)
//   service ~assert_position  erfinv_stage/AssertPosition: the carriage is at `position` (homed
//                             by hand); until then (~position_known_at_start false) every move is
//                             refused and joint_states carries NaN
//   topic   ~heartbeat        std_msgs/Empty: a client's heartbeat (StageDriverClient sends it
//                             while it waits for a move); ~heartbeat_timeout (StageDriver)
// An EStopMonitor (estop_monitor.hpp) polls the e-stop input of ~estop/source: a gpiod input line
// (~estop/offset), the HAL component's estop pin (backend hal), or, on the mock, a simulated
// button pressed and released by std_msgs/Bool on ~mock/estop.
#pragma once

#include <ros/ros.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Empty.h>
#include <std_srvs/Trigger.h>

#include <functional>
#include <memory>
#include <string>

#include "erfinv_stage/ros/callback_thread.hpp"
#include "erfinv_stage/ros/messages.hpp"
#include "erfinv_stage/timing/estop_monitor.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"

namespace erfinv_stage {

struct EStopConfig {
  std::string source = "none";  // none, gpiod (chip, offset), hal (a pin), mock (~mock/estop)
  std::string chip = "gpiochip0";
  int offset = -1;           // -1: no e-stop input
  bool active_low = true;    // pressed = low (normally closed to ground)
  double poll_period = 0.001;  // s
  std::string consumer = "erfinv_stage";
};

class StageSafety {
 public:
  using Log = std::function<void(const std::string&)>;
  // travel_min/max (mm) bound ~assert_position. `hal_estop` reads the HAL pin (source hal).
  // Throws BackendError when the e-stop line cannot be opened. `driver` must outlive this.
  StageSafety(const ros::NodeHandle& pnh, StageDriver& driver, double travel_min,
              double travel_max, const EStopConfig& estop, Log warn,
              std::function<bool()> hal_estop = nullptr);
  ~StageSafety();

  bool has_estop_input() const { return static_cast<bool>(monitor_); }
  bool estop_input_active() const { return monitor_ && monitor_->active(); }

 private:
  bool on_stop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_disable(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_enable(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_assert(AssertPosition::Request& req, AssertPosition::Response& res);
  // Stops whatever runs and waits for rest; false (with res filled) when rest did not come.
  bool stop_and_wait(const std::string& reason, std_srvs::Trigger::Response& res, bool* moved);

  StageDriver& driver_;
  double travel_min_, travel_max_;
  Log warn_;
  std::unique_ptr<EStopInput> estop_input_;
  SettableEStop* simulated_ = nullptr;  // source mock: the input ~mock/estop sets
  std::unique_ptr<EStopMonitor> monitor_;
  CallbackThread thread_;  // before the servers: they are shut down first
  ros::ServiceServer stop_srv_, disable_srv_, enable_srv_, reset_srv_, assert_srv_;
  ros::Subscriber heartbeat_sub_, mock_estop_sub_;
};

}  // namespace erfinv_stage
