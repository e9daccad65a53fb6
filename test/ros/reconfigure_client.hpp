// A dynamic_reconfigure client for the rostests: reads a server's configuration from its latched
// ~parameter_updates and sets one through its ~set_parameters service.
// Not dynamic_reconfigure::Client: its latest configuration is a default-constructed Config whose
// bool members are uninitialised until __fromMessage__ reads them, and reading them is undefined
// (UBSan under scripts/test --sanitize: "load of value 32, which is not a valid value for type
// 'bool'" in config_tools.h). Here every configuration starts from the generated defaults.
#pragma once

#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <ros/ros.h>
#include <ros/topic.h>

#include <optional>
#include <string>
#include <utility>

namespace erfinv_stage {

template <class ConfigType>
class ReconfigureClient {
 public:
  explicit ReconfigureClient(std::string server) : server_(std::move(server)) {}

  // The server's configuration as last published; none within the timeout: nullopt.
  std::optional<ConfigType> current(ros::Duration timeout) const {
    const auto msg = ros::topic::waitForMessage<dynamic_reconfigure::Config>(
        server_ + "/parameter_updates", timeout);
    if (!msg) return std::nullopt;
    ConfigType config = ConfigType::__getDefault__();
    dynamic_reconfigure::Config copy = *msg;  // __fromMessage__ takes a non-const reference
    if (!config.__fromMessage__(copy)) return std::nullopt;
    return config;
  }

  // Sends the configuration; true when the server answered (it clamps and may refuse values).
  bool set(const ConfigType& config) const {
    dynamic_reconfigure::Reconfigure srv;
    config.__toMessage__(srv.request.config);
    return ros::service::call(server_ + "/set_parameters", srv);
  }

 private:
  std::string server_;
};

}  // namespace erfinv_stage
