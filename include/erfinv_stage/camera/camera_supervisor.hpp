// Keeps one camera streaming: opens and configures it, restarts it when it is lost (Aravis's
// control-lost signal, a failed health read or command), and runs every device call (software
// triggers, exposure and gain changes, the health read) on a control thread of its own, so that
// no caller (a ROS callback) ever waits on the camera. Frames come on the camera's stream thread.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "erfinv_stage/camera/aravis_camera.hpp"

namespace erfinv_stage {

enum class CameraState {
  kConnecting,  // not connected yet (or not found): retrying
  kStreaming,   // configured and acquiring
  kLost,        // was streaming, is gone: retrying
  kRefused,     // the camera refused the configuration: retrying (a swapped camera may take it)
};
const char* to_string(CameraState state);

struct CameraStatus {
  CameraState state = CameraState::kConnecting;
  std::string reason;          // why not streaming (lost: why it was lost); what happened last
  std::string retry_error;     // why the last reconnection failed (the cameras found)
  CameraDescription camera;    // the one connected (or last connected)
  AppliedSettings settings;    // what it took
  StreamCounters counters;     // over every connection
  std::optional<double> temperature_c;
  unsigned connects = 0;       // successful connections (1 + reconnections)
  unsigned losses = 0;
};

class CameraSupervisor {
 public:
  struct Options {
    CameraConfig config;
    double reconnect_period_s = 1.0;
    double health_period_s = 1.0;
  };
  using FrameCallback = AravisCamera::FrameCallback;
  using StatusCallback = std::function<void(const CameraStatus&)>;

  // `on_status` runs on the control thread (or in start()) at every state change.
  CameraSupervisor(Options options, FrameCallback on_frame, StatusCallback on_status);
  ~CameraSupervisor();

  // Connects once, now, then starts the control thread. Throws InvalidArgument when the camera
  // refuses the configuration (a start-up error); a camera that is not there is not an error:
  // the status says why (listing the cameras found) and the control thread keeps trying.
  void start();
  // Queued for the control thread; a failure marks the camera lost.
  void software_trigger();
  void set_exposure_time_us(double us);
  void set_gain(double gain);
  CameraStatus status() const;

 private:
  using Command = std::function<void(AravisCamera&)>;
  void run();
  void connect();
  void lose(const std::string& reason);
  void set_state(CameraState state, const std::string& reason);
  void queue(Command command);

  Options options_;
  FrameCallback on_frame_;
  StatusCallback on_status_;
  std::unique_ptr<AravisCamera> camera_;  // control thread only (after start)
  StreamCounters base_counters_;          // of the connections before this one

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Command> commands_;
  CameraStatus status_;
  bool quit_ = false;
  std::thread thread_;
};

}  // namespace erfinv_stage
