// The exact step schedule of a move: the time of every STEP active edge and DIR change, plus
// the camera trigger edges, on the plan's own time axis (s).
//
// Step k fires when the planned carriage reaches the grid point x_origin + n * step_mm (its
// motor count after the step). The time comes from the segment's own inverse time_at(x): closed
// form inside an erfinv window, the segment's solver elsewhere. Every time is then certified:
// the planned position 10 ns before and after must bracket the grid point; where it does not,
// a bracketed Boost toms748 solve to 1 ns replaces it. So every step time is within 10 ns of
// the true crossing, whatever the segment type.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "erfinv_stage/core/exposure_window.hpp"
#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/timing/drive_config.hpp"
#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

// The drive's logic lines, as one backend interface sees them.
enum class DriveLine : std::uint8_t { kStep = 0, kDir = 1, kEnable = 2, kTrigger = 3 };
constexpr int kDriveLineCount = 4;
const char* to_string(DriveLine line);

// One logical edge (active = the line's asserted level; backends map it to volts).
struct LineEdge {
  double t = 0;  // s, plan time
  DriveLine line = DriveLine::kStep;
  bool active = false;
  std::int32_t step = -1;  // the step this STEP/DIR edge belongs to (DIR: the step it precedes)
};

struct TriggerConfig {
  enum class Mode {
    kWidth,  // trigger-width exposure: the pulse is the exposure (rise at start, fall at end)
    kEdge,   // edge-triggered camera: the rise starts the exposure; fixed pulse width
  };
  bool enabled = true;
  Mode mode = Mode::kWidth;
  double pulse_width = 1e-3;  // s, edge mode only
  // pulse_train (one camera in trigger-width mode): short frame pulses before and after the long
  // exposure pulse. Pre frame k (1..pre_frames) spans [start - k P, start - k P + w], post frame
  // k [end + k P - w, end + k P] (P = frame_period, w = frame_width): no frame inside the
  // exposure. Checked by place_trigger: P >= min_frame_period (the camera's), 0 < w < P, every
  // pulse inside the move.
  int pre_frames = 0, post_frames = 0;
  double frame_period = 0.01;      // s
  double frame_width = 0.001;      // s
  double min_frame_period = 0.0;   // s, the camera's shortest frame period
};

// LineEdge::step of a frame pulse's trigger edges (the exposure pulse's is -1).
constexpr std::int32_t kFramePulseStep = -2;

struct DirChange {
  double t = 0;         // s
  int dir = 1;          // +1 / -1: the direction of the steps that follow
  std::size_t before_step = 0;
};

struct StepSchedule {
  DriveConfig drive;
  double t_begin = 0, t_end = 0;  // s, the move's span (plan time)
  double x_origin = 0;            // mm, position of motor count 0
  std::int64_t count_begin = 0;   // motor count at t_begin
  int initial_dir = 1;            // direction DIR must show before the first step

  std::vector<double> t;         // s, STEP active edges, strictly increasing
  std::vector<std::int8_t> dir;  // +1 / -1 per step
  std::vector<double> v;         // mm/s, planned (signed) velocity at each step
  std::vector<std::int64_t> count;  // motor count after each step
  std::vector<DirChange> dir_changes;

  bool has_trigger = false;
  double trigger_rise = 0, trigger_fall = 0;  // s
  std::vector<double> frame_rise;  // s, the frame pulses (TriggerConfig pre/post_frames), sorted
  double frame_width = 0;          // s

  std::size_t numeric_fallbacks = 0;  // steps whose segment time_at failed the 10 ns certificate

  std::size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
  // The motor counts this schedule steps on (count 0 at x_origin).
  StepGrid grid() const { return drive.grid(x_origin); }
  // Motor count and position after step k (k < size()).
  std::int64_t count_after(std::size_t k) const { return count[k]; }
  double position_after(std::size_t k) const { return grid().position(count[k]); }
  double position_begin() const { return grid().position(count_begin); }
  double position_end() const;
  // DIR's logical level for a direction of motion (with the drive's polarity).
  bool dir_level(int direction) const { return (direction * drive.direction_polarity) > 0; }
  // Every edge (STEP active/inactive, DIR, trigger) in time order.
  std::vector<LineEdge> edges() const;
  // edges().size(), without building them.
  std::size_t edge_count() const {
    return 2 * t.size() + dir_changes.size() + (has_trigger ? 2 : 0) + 2 * frame_rise.size();
  }
};

// The schedule of `move` on a grid x_origin + n * step_mm, starting at motor count
// count_begin (the carriage's count when the move starts; the move's start must lie within
// half a step of it). Not validated: call validate_step_schedule() before playing it.
StepSchedule build_step_schedule(const Trajectory& move, const DriveConfig& drive,
                                 double x_origin, std::int64_t count_begin,
                                 const std::optional<ExposureWindow>& exposure = std::nullopt,
                                 const TriggerConfig& trigger = TriggerConfig{});

// A capture plan on a grid through its own start x0 (count 0), trigger on its exposure window.
StepSchedule build_step_schedule(const CapturePlan& plan, const DriveConfig& drive,
                                 const TriggerConfig& trigger = TriggerConfig{});

// A schedule from given step times and directions (benchmarks, stop ramps, tests). v is
// estimated from the intervals.
StepSchedule step_schedule_from_times(const DriveConfig& drive, double x_origin,
                                      std::int64_t count_begin, double t_begin, double t_end,
                                      std::vector<double> t, std::vector<std::int8_t> dir);

}  // namespace erfinv_stage
