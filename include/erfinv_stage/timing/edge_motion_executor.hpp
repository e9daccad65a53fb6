// A job's step schedule played edge by edge: the StepExecutor (a user-space real-time thread,
// absolute deadlines) on a DriveBackend (mock STR4, libgpiod lines). Soft timing on a stock
// kernel; see step_executor.hpp for its safety rules.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/motion_executor.hpp"
#include "erfinv_stage/timing/step_executor.hpp"

namespace erfinv_stage {

class EdgeMotionExecutor : public MotionExecutor {
 public:
  // The backend and clock must outlive the executor.
  EdgeMotionExecutor(DriveBackend& backend, Clock& clock, ExecutorConfig config);

  std::string name() const override { return backend_.name(); }
  const RealtimeConfig& realtime() const override { return steps_.config().realtime; }
  void clear_history() override { backend_.clear_history(); }
  void start(std::shared_ptr<const StageJob> job, std::int64_t start_ns) override;
  bool busy() const override { return steps_.busy(); }
  ExecutionResult wait() override { return steps_.wait(); }
  void request_stop(const std::string& reason) override { steps_.request_stop(reason); }
  ExecutorProgress progress() const override { return steps_.progress(); }
  void set_enabled(bool on, std::int64_t now_ns) override;
  std::vector<MotionSample> executed_motion(const StageJob& job,
                                            const ExecutionResult& result) const override;
  bool ground_truth(std::vector<MotionSample>* motion) const override {
    return backend_.ground_truth(motion);
  }
  bool played_edges_since(std::size_t from, std::vector<EdgeRecord>* out,
                          std::size_t* recorded) const override {
    *recorded = steps_.played_edges_since(from, out);
    return !steps_.played_edges_overflowed();
  }
  bool ground_truth_since(std::size_t from, std::vector<MotionSample>* out,
                          std::size_t* recorded) const override {
    return backend_.ground_truth_since(from, out, recorded);
  }
  std::vector<std::string> faults() const override { return backend_.faults(); }
  std::uint64_t rule_violations() const override { return backend_.rule_violations(); }

  DriveBackend& backend() { return backend_; }
  const StepExecutor& steps() const { return steps_; }

 private:
  DriveBackend& backend_;
  StepExecutor steps_;
};

}  // namespace erfinv_stage
