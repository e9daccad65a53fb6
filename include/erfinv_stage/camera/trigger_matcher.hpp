// Pairs camera frames with the triggers the stage driver announced (ExposureEvent), in sequence:
// the oldest announced trigger takes the oldest frame that arrived in its window
// [earliest_ns, latest_ns] (host clock). A matched frame is stamped with the trigger's exposure
// start; any other frame keeps its own (mapped camera) stamp. Hardware triggers are announced
// after the move, so a frame may wait up to `hold_ns` for its announcement; software triggers are
// announced before they are sent (hold 0). A trigger whose window passes without a frame is
// missed (aravis#818: sparse triggers whose first frame a camera drops): counted, and returned by
// take_missed(). Frames leave in arrival order. Not thread-safe (FrameStamper locks it).
#pragma once

#include <any>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace erfinv_stage {

struct AnnouncedTrigger {
  std::string trajectory_id;
  std::int64_t stamp_ns = 0;     // what its frame is stamped with: the exposure start
  std::int64_t earliest_ns = 0;  // its frame cannot arrive before (the trigger edge)
  std::int64_t latest_ns = 0;    // nor after (exposure end + the camera's latency bound)
};

struct MatcherFrame {
  std::uint64_t frame_id = 0;
  std::int64_t arrival_ns = 0;  // host clock
  std::int64_t mapped_ns = 0;   // the camera's timestamp on the host clock
  std::any payload;             // the image, carried through
};

struct ReleasedFrame {
  MatcherFrame frame;
  bool matched = false;
  std::string trajectory_id;  // matched: the trigger's
  std::int64_t stamp_ns = 0;  // matched: the exposure start; else the mapped camera stamp
};

class TriggerMatcher {
 public:
  explicit TriggerMatcher(std::int64_t hold_ns = 0);

  void announce(AnnouncedTrigger trigger);
  void add_frame(MatcherFrame frame);
  // Frames that can go now, in arrival order: matched ones, and those whose hold has passed.
  // Triggers whose window has passed become missed.
  std::vector<ReleasedFrame> release(std::int64_t now_ns);
  // The camera is gone: every held frame goes out unmatched, every pending trigger is missed.
  std::vector<ReleasedFrame> flush();
  std::vector<AnnouncedTrigger> take_missed();

  std::size_t held_frames() const { return frames_.size(); }
  std::size_t pending_triggers() const { return triggers_.size(); }
  std::uint64_t matched_count() const { return matched_; }
  std::uint64_t missed_count() const { return missed_total_; }
  std::int64_t hold_ns() const { return hold_ns_; }

 private:
  struct Held {
    MatcherFrame frame;
    bool matched = false;
    AnnouncedTrigger trigger;
  };
  static bool fits(const AnnouncedTrigger& t, const MatcherFrame& f) {
    return f.arrival_ns >= t.earliest_ns && f.arrival_ns <= t.latest_ns;
  }
  void match();
  void miss(const AnnouncedTrigger& t);

  std::int64_t hold_ns_;
  std::deque<Held> frames_;
  std::deque<AnnouncedTrigger> triggers_;
  std::vector<AnnouncedTrigger> missed_;
  std::uint64_t matched_ = 0, missed_total_ = 0;
};

}  // namespace erfinv_stage
