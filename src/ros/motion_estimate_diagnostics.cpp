#include "erfinv_stage/ros/motion_estimate_diagnostics.hpp"

#include <string>

namespace erfinv_stage {

void add_motion_estimate_diagnostics(diagnostic_updater::DiagnosticStatusWrapper& st,
                                     const MotionEstimate& e) {
  st.add("status", to_string(e.status));
  st.add("frames", e.frames);
  st.add("frames tracked", e.frames_tracked);
  st.add("frames lost (lost tracking)", e.frames_lost);
  st.add("frames in the exposure window", e.frames_in_window);
  st.add("template re-initialisations", e.reinitialisations);
  st.add("cross-track RMS (px)", e.cross_track_rms_px);
  if (e.fitted) {
    st.add("latency (ms)", e.fit.latency * 1e3);
    st.add("latency std err (ms)", e.fit.latency_stderr * 1e3);
    st.add("scale", e.fit.scale);
    st.add("scale std err", e.fit.scale_stderr);
    st.add("position jumps", e.fit.jumps.size());
    double total = 0;
    for (const PositionJump& j : e.fit.jumps) total += j.size;
    st.add("position jumps total (mm)", total);
    st.add("residual RMS (mm)", e.fit.residual_rms);
    std::string held;
    for (const std::string& u : e.unobservable) held += (held.empty() ? "" : ", ") + u;
    st.add("unobservable (held at executed)", held);
    st.add("model comparison vs executed", e.fit.comparison.summary());
    st.add("fit supported", e.fit.comparison.supports_fit);
    st.add("samples used", e.fit.samples_used);
  }
  if (!e.ok()) st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "refinement could not run: " + e.reason);
  else if (e.fit.comparison.supports_fit) st.summary(diagnostic_msgs::DiagnosticStatus::OK, "measured PSF");
  else st.summary(diagnostic_msgs::DiagnosticStatus::OK, "consistent with executed motion");
}

}  // namespace erfinv_stage
