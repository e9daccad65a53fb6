// A whole stage move as a chain of segments, each monotone in x or at rest. The step schedule
// inverts each segment exactly (closed form in an erfinv window, <= 1 ns numerically elsewhere).
#pragma once

#include <memory>
#include <vector>

namespace erfinv_stage {

struct TrajectoryState {
  double t = 0, x = 0, v = 0, a = 0;  // s, mm, mm/s, mm/s^2
};

class TrajectorySegment {
 public:
  virtual ~TrajectorySegment() = default;
  virtual double t_begin() const = 0;
  virtual double t_end() const = 0;
  virtual TrajectoryState state(double t) const = 0;  // t clamped to [t_begin, t_end]
  // +1 increasing x, -1 decreasing, 0 at rest.
  virtual int direction() const = 0;
  // The time in [t_begin, t_end] at which the segment is at x (between its end positions).
  virtual double time_at(double x) const = 0;
  virtual bool in_exposure() const = 0;  // part of the exposure window
  // Largest |v| and |a| over the segment. The defaults sample densely; segments with a closed
  // form override them.
  virtual double peak_speed() const;
  virtual double peak_acceleration() const;
  // Integral of a(t)^2 over the segment (for the control effort, eq. 15), by adaptive
  // Gauss-Kronrod quadrature unless overridden.
  virtual double acceleration_squared_integral() const;
};

class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<std::shared_ptr<const TrajectorySegment>> segments);

  double t_begin() const;
  double t_end() const;
  TrajectoryState state(double t) const;  // clamped to [t_begin, t_end]
  std::vector<TrajectoryState> sample(double dt) const;  // includes both end points
  double peak_speed() const;         // max |v| over the move, mm/s
  double peak_acceleration() const;  // max |a| over the move, mm/s^2
  // E = sqrt(integral of a^2 dt) over the whole move, mm s^-1.5 (eq. 15 applied to the move).
  double control_effort() const;
  const std::vector<std::shared_ptr<const TrajectorySegment>>& segments() const { return segments_; }

 private:
  std::vector<std::shared_ptr<const TrajectorySegment>> segments_;
};

}  // namespace erfinv_stage
