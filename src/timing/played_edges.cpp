#include "erfinv_stage/timing/played_edges.hpp"

#include <stdexcept>

namespace erfinv_stage {

PlayedEdges::PlayedEdges(std::shared_ptr<const StepSchedule> schedule, std::int64_t start_ns)
    : schedule_(std::move(schedule)), start_ns_(start_ns) {
  if (!schedule_) throw std::logic_error("PlayedEdges: no schedule");
  grid_ = schedule_->grid();
  count_ = schedule_->count_begin;
  position_ = schedule_->position_begin();
}

void PlayedEdges::add(const EdgeRecord* edges, std::size_t n, std::vector<MotionSample>* motion) {
  if (edges_ == 0 && n > 0) motion->push_back({start_ns_, position_});
  for (std::size_t k = 0; k < n; ++k) {
    const EdgeRecord& e = edges[k];
    if (e.stop_ramp) stopping_ = true;
    if (e.line == DriveLine::kStep && e.active) {
      if (e.step >= 0) count_ = schedule_->count[static_cast<std::size_t>(e.step)];
      position_ = grid_.position(count_);
      motion->push_back({e.actual_ns, position_});
    } else if (e.line == DriveLine::kTrigger && e.step != kFramePulseStep) {
      if (e.active) {
        rise_ns_ = e.actual_ns;  // as the executor: the last rise counts
        rise_x_ = position_;
      } else if (rise_ns_ >= 0 && fall_ns_ < 0) {
        fall_ns_ = e.actual_ns;
        fall_x_ = position_;
        fall_on_stop_ = e.stop_ramp;
      }
    }
  }
  edges_ += n;
}

}  // namespace erfinv_stage
