// Maps a camera's timestamps (its own clock) to the host clock: a least-squares line, offset and
// rate, through host - camera over the last `window` frames. The host stamp of a frame is its
// arrival, so the offset includes the mean latency from the camera's timestamp (exposure start on
// most cameras) to the frame's arrival; the residual (RMS of the window about the line) is how
// far any one mapped stamp may be off, and is what the diagnostics show. A jump beyond
// `reset_threshold_s` (a camera that restarted its clock) starts the fit afresh.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

namespace erfinv_stage {

class ClockOffsetEstimator {
 public:
  // window >= 2 samples; the rate is fitted once the window spans at least min_rate_span_s.
  // Over a short span the arrival jitter swamps any real drift (a camera clock is off by tens of
  // ppm; the GigE fake on a loaded host gave a "rate" of -3000 ppm over 2.5 s): no rate then.
  explicit ClockOffsetEstimator(std::size_t window = 64, double reset_threshold_s = 1.0,
                                double min_rate_span_s = 10.0);

  void add(std::int64_t camera_ns, std::int64_t host_ns);
  void reset();

  bool ready() const { return !samples_.empty(); }
  std::size_t samples() const { return samples_.size(); }
  std::size_t resets() const { return resets_; }
  // Host time of a camera timestamp. Throws std::logic_error before the first sample.
  std::int64_t to_host(std::int64_t camera_ns) const;
  double offset_s() const;        // host - camera at the newest sample, s
  double rate_ppm() const { return rate_ * 1e6; }  // how much faster the host clock runs
  double residual_rms_s() const { return residual_rms_; }
  double residual_max_s() const { return residual_max_; }

 private:
  struct Sample {
    std::int64_t camera_ns;
    std::int64_t host_ns;
  };
  void fit();
  double predicted_diff_s(std::int64_t camera_ns) const;  // host - camera, s

  std::size_t window_;
  double reset_threshold_s_, min_rate_span_s_;
  std::deque<Sample> samples_;
  std::int64_t origin_camera_ns_ = 0, origin_diff_ns_ = 0;  // keeps the doubles small
  double intercept_ = 0, rate_ = 0;                          // diff - origin = intercept + rate * x
  double residual_rms_ = 0, residual_max_ = 0;
  std::size_t resets_ = 0;
};

}  // namespace erfinv_stage
