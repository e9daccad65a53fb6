#include "erfinv_stage/camera/camera_supervisor.hpp"

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

const char* to_string(CameraState s) {
  switch (s) {
    case CameraState::kConnecting: return "connecting";
    case CameraState::kStreaming: return "streaming";
    case CameraState::kLost: return "lost";
    case CameraState::kRefused: return "configuration refused";
  }
  return "?";
}

namespace {

StreamCounters operator+(const StreamCounters& a, const StreamCounters& b) {
  return {a.completed + b.completed, a.incomplete + b.incomplete, a.underruns + b.underruns,
          a.frame_id_gaps + b.frame_id_gaps,
          b.last_incomplete.empty() ? a.last_incomplete : b.last_incomplete, a.unused + b.unused};
}

}  // namespace

CameraSupervisor::CameraSupervisor(Options options, FrameCallback on_frame, StatusCallback on_status)
    : options_(std::move(options)), on_frame_(std::move(on_frame)), on_status_(std::move(on_status)) {
  validate(options_.config);
  require_positive("reconnect_period", options_.reconnect_period_s);
  require_positive("health_period", options_.health_period_s);
}

CameraSupervisor::~CameraSupervisor() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  camera_.reset();
}

void CameraSupervisor::set_state(CameraState state, const std::string& reason) {
  CameraStatus copy;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status_.state = state;
    status_.reason = reason;
    copy = status_;
  }
  if (on_status_) on_status_(copy);
}

void CameraSupervisor::connect() {
  auto camera = std::make_unique<AravisCamera>(options_.config.camera_id);  // CameraNotFound
  const AppliedSettings applied = camera->configure(options_.config);      // InvalidArgument
  camera->start(options_.config.buffer_count, on_frame_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status_.camera = camera->description();
    status_.settings = applied;
    status_.retry_error.clear();
    ++status_.connects;
  }
  camera_ = std::move(camera);
  set_state(CameraState::kStreaming, status_.connects > 1 ? "reconnected" : "connected");
}

void CameraSupervisor::start() {
  try {
    connect();
  } catch (const InvalidArgument& e) {
    set_state(CameraState::kRefused, e.what());
    throw;
  } catch (const std::exception& e) {
    set_state(CameraState::kConnecting, e.what());
  }
  thread_ = std::thread([this] { run(); });
}

// Says so at once: tearing a gone GigE camera down takes seconds of timeouts.
void CameraSupervisor::lose(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++status_.losses;
  }
  set_state(CameraState::kLost, reason);
  if (camera_) {
    camera_->stop();
    base_counters_ = base_counters_ + camera_->counters();
  }
  camera_.reset();
}

void CameraSupervisor::run() {
  using Clock = std::chrono::steady_clock;
  const auto period = [](double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  };
  auto next_health = Clock::now() + period(options_.health_period_s);
  auto next_connect = Clock::now() + period(options_.reconnect_period_s);
  std::unique_lock<std::mutex> lock(mutex_);
  while (!quit_) {
    const auto wake_at = camera_ ? std::min(next_health, Clock::now() + std::chrono::milliseconds(50))
                                 : next_connect;
    wake_.wait_until(lock, wake_at, [this] { return quit_ || !commands_.empty(); });
    if (quit_) break;
    std::deque<Command> commands;
    commands.swap(commands_);
    lock.unlock();

    if (!camera_) {
      commands.clear();  // nothing to trigger or set: a trigger for a gone camera is missed
      if (Clock::now() >= next_connect) {
        next_connect = Clock::now() + period(options_.reconnect_period_s);
        try {
          connect();
        } catch (const InvalidArgument& e) {
          set_state(CameraState::kRefused, e.what());
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> l(mutex_);
          status_.retry_error = e.what();  // the state (and why it is lost) stays
          if (status_.state != CameraState::kLost) status_.reason = e.what();
        }
      }
    } else {
      try {
        for (Command& c : commands) c(*camera_);
        if (Clock::now() >= next_health) {
          next_health = Clock::now() + period(options_.health_period_s);
          const std::optional<double> t = camera_->read_health();
          std::lock_guard<std::mutex> l(mutex_);
          status_.temperature_c = t;
          status_.counters = base_counters_ + camera_->counters();
        }
        if (camera_->lost()) lose(camera_->lost_reason());
      } catch (const InvalidArgument& e) {
        std::lock_guard<std::mutex> l(mutex_);  // a refused value: the camera is fine
        status_.reason = e.what();
      } catch (const std::exception& e) {
        lose(std::string("camera lost: ") + e.what());
      }
      if (!camera_) next_connect = Clock::now() + period(options_.reconnect_period_s);
    }
    lock.lock();
  }
}

void CameraSupervisor::queue(Command command) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    commands_.push_back(std::move(command));
  }
  wake_.notify_all();
}

void CameraSupervisor::software_trigger() {
  queue([](AravisCamera& c) { c.software_trigger(); });
}

// A value the camera refuses is refused here (logged by the caller through the status), the
// camera stays as it was.
void CameraSupervisor::set_exposure_time_us(double us) {
  queue([this, us](AravisCamera& c) {
    try {
      const double v = c.set_exposure_time_us(us);
      options_.config.exposure_time_us = v;  // a reconnection keeps it (control thread only)
      std::lock_guard<std::mutex> lock(mutex_);
      status_.settings.exposure_time_us = v;
    } catch (const InvalidArgument& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      status_.reason = e.what();
    }
  });
}

void CameraSupervisor::set_gain(double gain) {
  queue([this, gain](AravisCamera& c) {
    try {
      const double v = c.set_gain(gain);
      options_.config.gain = v;
      std::lock_guard<std::mutex> lock(mutex_);
      status_.settings.gain_value = v;
    } catch (const InvalidArgument& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      status_.reason = e.what();
    }
  });
}

CameraStatus CameraSupervisor::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

}  // namespace erfinv_stage
