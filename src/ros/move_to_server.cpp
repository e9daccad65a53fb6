#include "erfinv_stage/ros/move_to_server.hpp"

#include <chrono>
#include <future>
#include <memory>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/timing/positioning_job.hpp"

namespace erfinv_stage {

namespace {
constexpr double kRestMargin = 30.0;  // s beyond the move's own duration and lead before giving up
}

MoveToServer::MoveToServer(const ros::NodeHandle& pnh, StageDriver& driver, const StageDriverParams& params,
                           Log info, Log warn)
    : driver_(driver), p_(params), info_(std::move(info)), warn_(std::move(warn)) {
  srv_ = thread_.handle(pnh).advertiseService("move_to", &MoveToServer::on_move_to, this);
}

bool MoveToServer::on_move_to(MoveTo::Request& req, MoveTo::Response& res) {
  res.final_position = driver_.position();
  res.success = false;
  auto done = std::make_shared<std::promise<JobReport>>();
  std::future<JobReport> report = done->get_future();
  double duration = 0;
  StageDriver::Submission sub;
  try {
    sub = driver_.submit([&](const CarriagePosition& carriage) {
      auto job = PositioningJob::make(req.position, req.speed, p_.setup, carriage);
      duration = job ? job->duration() : 0.0;
      return job;
    }, {nullptr, nullptr, nullptr, [done](const JobReport& r) { done->set_value(r); }});
  } catch (const std::exception& e) {
    res.message = std::string("bad move: ") + e.what();
    warn_("move_to refused: " + res.message);
    return true;
  }
  if (sub.refused != StageDriver::Refusal::kNone) {
    res.message = driver_.describe(sub.refused);
    warn_("move_to refused: " + res.message);
    return true;
  }
  if (!sub.ticket) {
    res.success = true;
    res.message = "already at " + number(res.final_position) + " mm";
    return true;
  }
  const double timeout = duration + p_.driver.lead_time + kRestMargin;
  if (report.wait_for(std::chrono::duration<double>(timeout)) != std::future_status::ready) {
    driver_.stop("move_to did not end in time");
    res.message = "the positioning move did not end within " + number(timeout) + " s; stopping";
    return true;
  }
  const JobReport r = report.get();
  info_(r.summary);
  res.success = r.success;
  res.final_position = r.final_position;
  res.aborted_late = r.execution.aborted;
  res.message = r.summary;
  return true;
}

}  // namespace erfinv_stage
