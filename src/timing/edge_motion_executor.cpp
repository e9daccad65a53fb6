#include "erfinv_stage/timing/edge_motion_executor.hpp"

#include <stdexcept>

#include "erfinv_stage/timing/executed_motion.hpp"

namespace erfinv_stage {

EdgeMotionExecutor::EdgeMotionExecutor(DriveBackend& backend, Clock& clock, ExecutorConfig config)
    : backend_(backend), steps_(backend, clock, config) {}

void EdgeMotionExecutor::start(std::shared_ptr<const StageJob> job, std::int64_t start_ns) {
  if (!job) throw std::logic_error("EdgeMotionExecutor: no job");
  steps_.start(job->schedule(), start_ns);
}

void EdgeMotionExecutor::set_enabled(bool on, std::int64_t now_ns) {
  backend_.write(DriveLine::kEnable, on, now_ns);
}

std::vector<MotionSample> EdgeMotionExecutor::executed_motion(const StageJob& job,
                                                              const ExecutionResult& result) const {
  return erfinv_stage::executed_motion(*job.schedule(), result);
}

}  // namespace erfinv_stage
