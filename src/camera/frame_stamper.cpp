#include "erfinv_stage/camera/frame_stamper.hpp"

namespace erfinv_stage {

FrameStamper::FrameStamper(std::int64_t hold_ns, std::size_t offset_window, Sink sink)
    : offset_(offset_window), matcher_(hold_ns), sink_(std::move(sink)) {}

void FrameStamper::add_frame(std::uint64_t frame_id, std::int64_t camera_ns, std::int64_t arrival_ns,
                             std::any payload, std::int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  MatcherFrame f;
  f.frame_id = frame_id;
  f.arrival_ns = arrival_ns;
  if (camera_ns > 0) {
    offset_.add(camera_ns, arrival_ns);
    f.mapped_ns = offset_.to_host(camera_ns);
  } else {
    f.mapped_ns = arrival_ns;  // no camera clock: the arrival is the best there is
  }
  f.payload = std::move(payload);
  ++stats_.frames;
  matcher_.add_frame(std::move(f));
  release(now_ns);
}

void FrameStamper::announce(AnnouncedTrigger trigger, std::int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  matcher_.announce(std::move(trigger));
  release(now_ns);
}

void FrameStamper::tick(std::int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  release(now_ns);
}

void FrameStamper::camera_lost() {
  std::lock_guard<std::mutex> lock(mutex_);
  emit(matcher_.flush());
  offset_.reset();
}

void FrameStamper::release(std::int64_t now_ns) { emit(matcher_.release(now_ns)); }

void FrameStamper::emit(std::vector<ReleasedFrame>&& frames) {
  for (ReleasedFrame& r : frames) {
    if (r.matched)
      stats_.last_stamp_error_s = static_cast<double>(r.frame.mapped_ns - r.stamp_ns) * 1e-9;
    sink_(std::move(r));
  }
  for (AnnouncedTrigger& t : matcher_.take_missed()) {
    stats_.last_missed.push_back(t.trajectory_id);
    if (stats_.last_missed.size() > 5) stats_.last_missed.erase(stats_.last_missed.begin());
    missed_.push_back(std::move(t));
  }
}

std::vector<AnnouncedTrigger> FrameStamper::take_missed() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<AnnouncedTrigger> out;
  out.swap(missed_);
  return out;
}

StamperStats FrameStamper::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  StamperStats s = stats_;
  s.matched = matcher_.matched_count();
  s.missed = matcher_.missed_count();
  s.offset_s = offset_.ready() ? offset_.offset_s() : NAN;
  s.residual_rms_s = offset_.residual_rms_s();
  s.residual_max_s = offset_.residual_max_s();
  s.rate_ppm = offset_.rate_ppm();
  s.offset_samples = offset_.samples();
  s.offset_resets = offset_.resets();
  return s;
}

}  // namespace erfinv_stage
