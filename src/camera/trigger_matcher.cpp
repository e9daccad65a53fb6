#include "erfinv_stage/camera/trigger_matcher.hpp"

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

TriggerMatcher::TriggerMatcher(std::int64_t hold_ns) : hold_ns_(hold_ns) {
  require_non_negative("trigger hold", static_cast<double>(hold_ns));
}

void TriggerMatcher::announce(AnnouncedTrigger trigger) {
  triggers_.push_back(std::move(trigger));
  match();
}

void TriggerMatcher::add_frame(MatcherFrame frame) {
  frames_.push_back({std::move(frame), false, {}});
  match();
}

void TriggerMatcher::miss(const AnnouncedTrigger& t) {
  missed_.push_back(t);
  ++missed_total_;
}

// In sequence: the oldest trigger takes the oldest unmatched frame in its window. A frame that
// arrived after the window of the oldest trigger closed means that trigger's frame is lost.
void TriggerMatcher::match() {
  bool progress = true;
  while (progress && !triggers_.empty()) {
    progress = false;
    const AnnouncedTrigger& t = triggers_.front();
    for (Held& h : frames_) {
      if (h.matched) continue;
      if (fits(t, h.frame)) {
        h.matched = true;
        h.trigger = t;
        ++matched_;
        triggers_.pop_front();
        progress = true;
        break;
      }
      if (h.frame.arrival_ns > t.latest_ns) {  // past its window: its frame will not come
        miss(t);
        triggers_.pop_front();
        progress = true;
        break;
      }
    }
  }
}

std::vector<ReleasedFrame> TriggerMatcher::release(std::int64_t now_ns) {
  while (!triggers_.empty() && triggers_.front().latest_ns < now_ns) {
    miss(triggers_.front());
    triggers_.pop_front();
    match();
  }
  // A frame goes when it is matched, or its hold is over; a matched frame takes the unmatched
  // ones before it along (their triggers would have come first).
  std::size_t last = 0;  // release frames_[0, last)
  for (std::size_t i = 0; i < frames_.size(); ++i)
    if (frames_[i].matched || now_ns - frames_[i].frame.arrival_ns >= hold_ns_) last = i + 1;
  std::vector<ReleasedFrame> out;
  out.reserve(last);
  for (std::size_t i = 0; i < last; ++i) {
    Held& h = frames_.front();
    ReleasedFrame r;
    r.matched = h.matched;
    r.trajectory_id = h.matched ? h.trigger.trajectory_id : std::string();
    r.stamp_ns = h.matched ? h.trigger.stamp_ns : h.frame.mapped_ns;
    r.frame = std::move(h.frame);
    out.push_back(std::move(r));
    frames_.pop_front();
  }
  return out;
}

std::vector<ReleasedFrame> TriggerMatcher::flush() {
  std::vector<ReleasedFrame> out = release(INT64_MAX - hold_ns_);
  while (!triggers_.empty()) {
    miss(triggers_.front());
    triggers_.pop_front();
  }
  return out;
}

std::vector<AnnouncedTrigger> TriggerMatcher::take_missed() {
  std::vector<AnnouncedTrigger> out;
  out.swap(missed_);
  return out;
}

}  // namespace erfinv_stage
