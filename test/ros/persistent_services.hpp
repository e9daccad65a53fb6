// Service calls over persistent connections, one per service name, for rostests.
// ros::service::call makes a non-persistent client: the server hangs up after its answer, and
// roscpp 1.15 (Debian 12's) may close the client's side on that hang-up (POLLRDHUP) before it
// has read the answer, so the call returns false though the service answered (ros_comm#1976).
// Seen under load: "events 8196" (POLLOUT | POLLRDHUP, no POLLIN) on the failed call's socket;
// 23 of 29000 non-persistent Trigger calls failed at load 9-11, 0 of 23000 persistent ones.
// A persistent connection is never hung up by the server, so that race cannot happen.
#pragma once

#include <ros/ros.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace erfinv_stage {
namespace test {

class PersistentServices {
 public:
  // Calls `name` (waiting up to `wait` s for it the first time, or after its server went away).
  // Calls of one service are serialised (roscpp's persistent client is not thread-safe on its
  // first call); different services run in parallel. False: no server, or the call failed.
  template <class Service>
  bool call(const std::string& name, Service& srv, double wait = 30.0) {
    Entry* e = nullptr;
    {
      std::lock_guard<std::mutex> l(mutex_);
      std::unique_ptr<Entry>& slot = clients_[name];
      if (!slot) slot = std::make_unique<Entry>();
      e = slot.get();
    }
    std::lock_guard<std::mutex> l(e->mutex);
    if (!e->client.isValid()) {
      if (!ros::service::waitForService(name, ros::Duration(wait))) return false;
      e->client = ros::NodeHandle().serviceClient<Service>(name, true);
    }
    return e->client.call(srv);
  }

 private:
  struct Entry {
    std::mutex mutex;
    ros::ServiceClient client;
  };
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Entry>> clients_;
};

}  // namespace test
}  // namespace erfinv_stage
