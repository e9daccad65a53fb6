// A LinuxCNC HAL session for a test: scripts/erfinv_hal with a config/hal file, started in
// the constructor (it waits for "ready") and ended (SIGTERM: halrun -U) in the destructor.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace erfinv_stage {
namespace test {

class HalSession {
 public:
  static std::string script() { return std::string(ERFINV_SOURCE_DIR) + "/scripts/erfinv_hal"; }
  // Empty when HAL can run here, else why not (erfinv_hal --check).
  static std::string unavailable() {
    // Opt-in (ERFINV_HAL_TESTS=1): these check the stepgen tick by tick, and POSIX HAL is not
    // real time here (a busy machine starves its servo thread). The rostest runs by default.
    const char* opt = std::getenv("ERFINV_HAL_TESTS");
    if (!opt || std::string(opt) != "1") return "set ERFINV_HAL_TESTS=1 to run the tick-level HAL tests";
    const std::string cmd = script() + " --check 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return "cannot run " + script();
    std::string out;
    char b[256];
    while (std::fgets(b, sizeof b, p)) out += b;
    return pclose(p) == 0 ? "" : (out.empty() ? "erfinv_hal --check failed" : out);
  }

  explicit HalSession(const std::string& config) {
    int fd[2];
    if (pipe(fd) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fd[1], 1);
      close(fd[0]);
      const std::string cfg = std::string(ERFINV_SOURCE_DIR) + "/config/hal/" + config;
      execl(script().c_str(), script().c_str(), cfg.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fd[1]);
    FILE* out = fdopen(fd[0], "r");
    char line[512];
    while (out && std::fgets(line, sizeof line, out)) {
      log_ += line;
      if (log_.find("erfinv_hal: ready") != std::string::npos) {
        ready_ = true;
        break;
      }
    }
    out_ = out;
  }
  ~HalSession() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
    if (out_) std::fclose(out_);
  }
  HalSession(const HalSession&) = delete;
  HalSession& operator=(const HalSession&) = delete;
  bool ready() const { return ready_; }
  const std::string& log() const { return log_; }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  bool ready_ = false;
  std::string log_;
};

// Holds /tmp/erfinv_hal.lock: no erfinv_hal session runs meanwhile.
class HalLock {
 public:
  HalLock() : fd_(open("/tmp/erfinv_hal.lock", O_CREAT | O_RDWR, 0666)) {
    if (fd_ >= 0) flock(fd_, LOCK_EX);
  }
  ~HalLock() {
    if (fd_ >= 0) close(fd_);
  }

 private:
  int fd_;
};

}  // namespace test
}  // namespace erfinv_stage
