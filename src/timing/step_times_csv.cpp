#include "erfinv_stage/timing/step_times_csv.hpp"

#include <cstdio>
#include <fstream>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

void write_step_times_csv(std::ostream& out, const StepSchedule& s, double t0) {
  out << "index,t_s,x_mm,dir\n";
  char line[128];
  for (std::size_t k = 0; k < s.size(); ++k) {
    // 1e-12 s and 1e-9 mm: below the schedule's own 10 ns bound and any step size.
    std::snprintf(line, sizeof line, "%zu,%.12f,%.9f,%d\n", k, s.t[k] - t0, s.position_after(k),
                  static_cast<int>(s.dir[k]));
    out << line;
  }
}

void write_step_times_csv(const std::string& path, const StepSchedule& s, double t0) {
  std::ofstream f(path);
  if (!f) throw InvalidArgument("step-times file '" + path + "'", NAN, "cannot be opened for writing");
  write_step_times_csv(f, s, t0);
  if (!f) throw InvalidArgument("step-times file '" + path + "'", NAN, "could not be written");
}

}  // namespace erfinv_stage
