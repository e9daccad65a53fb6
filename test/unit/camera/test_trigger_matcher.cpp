#include <gtest/gtest.h>

#include "erfinv_stage/camera/frame_stamper.hpp"
#include "erfinv_stage/camera/trigger_matcher.hpp"

using namespace erfinv_stage;

namespace {

constexpr std::int64_t kMs = 1000000;

MatcherFrame frame(std::uint64_t id, std::int64_t arrival_ms, std::int64_t mapped_ms) {
  MatcherFrame f;
  f.frame_id = id;
  f.arrival_ns = arrival_ms * kMs;
  f.mapped_ns = mapped_ms * kMs;
  f.payload = static_cast<int>(id);
  return f;
}

AnnouncedTrigger trigger(const std::string& id, std::int64_t stamp_ms, std::int64_t earliest_ms,
                         std::int64_t latest_ms) {
  return {id, stamp_ms * kMs, earliest_ms * kMs, latest_ms * kMs};
}

}  // namespace

// Software trigger: announced before it is sent, its frame goes out at once, with the
// exposure start of the event.
TEST(TriggerMatcher, SoftwareTriggerAnnouncedFirst) {
  TriggerMatcher m(0);
  m.announce(trigger("a", 990, 1000, 2000));
  m.add_frame(frame(1, 1040, 1030));
  const auto out = m.release(1040 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].matched);
  EXPECT_EQ(out[0].trajectory_id, "a");
  EXPECT_EQ(out[0].stamp_ns, 990 * kMs);
  EXPECT_EQ(std::any_cast<int>(out[0].frame.payload), 1);
  EXPECT_EQ(m.matched_count(), 1u);
  EXPECT_EQ(m.missed_count(), 0u);
}

// Hardware trigger: the driver announces after the move, so the frame waits (hold) for it.
TEST(TriggerMatcher, HardwareTriggerAnnouncedAfterTheFrame) {
  TriggerMatcher m(3000 * kMs);
  m.add_frame(frame(7, 1600, 1100));
  EXPECT_TRUE(m.release(2000 * kMs).empty());  // held
  m.announce(trigger("capture-1", 1000, 1000, 1500 + 1000));
  const auto out = m.release(2500 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].matched);
  EXPECT_EQ(out[0].stamp_ns, 1000 * kMs);
  EXPECT_EQ(m.held_frames(), 0u);
}

// A frame nobody announced leaves when its hold is over, with its own (mapped) stamp.
TEST(TriggerMatcher, UnannouncedFrameAfterHold) {
  TriggerMatcher m(500 * kMs);
  m.add_frame(frame(1, 1000, 980));
  EXPECT_TRUE(m.release(1499 * kMs).empty());
  const auto out = m.release(1500 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(out[0].matched);
  EXPECT_EQ(out[0].stamp_ns, 980 * kMs);
  EXPECT_TRUE(out[0].trajectory_id.empty());
}

// The long idle of aravis#818: an announced trigger whose frame never comes is missed once its
// window has passed, and named.
TEST(TriggerMatcher, MissedTriggerIsCountedAndNamed) {
  TriggerMatcher m(0);
  m.announce(trigger("lonely", 5000, 5000, 6000));
  EXPECT_TRUE(m.release(5999 * kMs).empty());
  EXPECT_EQ(m.missed_count(), 0u);
  m.release(6001 * kMs);
  EXPECT_EQ(m.missed_count(), 1u);
  const auto missed = m.take_missed();
  ASSERT_EQ(missed.size(), 1u);
  EXPECT_EQ(missed[0].trajectory_id, "lonely");
  EXPECT_TRUE(m.take_missed().empty());
  // A frame after the window is not taken for it.
  m.add_frame(frame(2, 6500, 6500));
  const auto out = m.release(6500 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(out[0].matched);
}

// In sequence: two triggers, the first frame lost (the camera dropped it). The frame in the
// second trigger's window goes to the second; the first is missed, not given the wrong frame.
TEST(TriggerMatcher, SequenceWithADroppedFrame) {
  TriggerMatcher m(0);
  m.announce(trigger("t1", 1000, 1000, 1100));
  m.announce(trigger("t2", 1200, 1200, 1300));
  m.add_frame(frame(11, 1250, 1240));
  const auto out = m.release(1250 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].trajectory_id, "t2");
  EXPECT_EQ(m.missed_count(), 1u);
  EXPECT_EQ(m.take_missed().at(0).trajectory_id, "t1");
}

// A frame before any window (a stray frame) does not take the trigger; the next one does. Frames
// leave in arrival order: the matched one takes the held stray one along.
TEST(TriggerMatcher, OrderIsKept) {
  TriggerMatcher m(10000 * kMs);
  m.add_frame(frame(1, 500, 500));    // stray
  m.add_frame(frame(2, 1300, 1010));  // the capture's
  m.announce(trigger("c", 1000, 1000, 2000));
  const auto out = m.release(2100 * kMs);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].frame.frame_id, 1u);
  EXPECT_FALSE(out[0].matched);
  EXPECT_EQ(out[1].frame.frame_id, 2u);
  EXPECT_TRUE(out[1].matched);
}

// Camera lost: held frames go out unmatched, pending triggers are missed.
TEST(TriggerMatcher, Flush) {
  TriggerMatcher m(10000 * kMs);
  m.add_frame(frame(1, 100, 100));
  m.announce(trigger("x", 5000, 5000, 6000));
  const auto out = m.flush();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(out[0].matched);
  EXPECT_EQ(m.missed_count(), 1u);
  EXPECT_EQ(m.pending_triggers(), 0u);
}

// FrameStamper: the offset estimate stamps unannounced frames; a matched frame records how far
// the camera's own stamp was from the exposure start.
TEST(FrameStamper, StampsAndStats) {
  std::vector<ReleasedFrame> got;
  FrameStamper s(0, 16, [&](ReleasedFrame&& r) { got.push_back(std::move(r)); });
  for (int i = 0; i < 10; ++i) {
    const std::int64_t cam = (100 + 10 * i) * kMs, arrival = cam + 2000 * kMs + 5 * kMs;
    s.add_frame(i + 1, cam, arrival, i, arrival);
  }
  ASSERT_EQ(got.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(got[i].stamp_ns, (100 + 10 * i) * kMs + 2005 * kMs);
  s.announce(trigger("m", 2200, 2200, 2400), 2200 * kMs);
  s.add_frame(11, 196 * kMs, 2201 * kMs, 11, 2201 * kMs);
  ASSERT_EQ(got.size(), 11u);
  EXPECT_TRUE(got.back().matched);
  EXPECT_EQ(got.back().stamp_ns, 2200 * kMs);
  const StamperStats st = s.stats();
  EXPECT_EQ(st.frames, 11u);
  EXPECT_EQ(st.matched, 1u);
  EXPECT_NEAR(st.last_stamp_error_s, (196 + 2005 - 2200) * 1e-3, 2e-3);
  s.announce(trigger("gone", 3000, 3000, 3100), 3000 * kMs);
  s.tick(3200 * kMs);
  EXPECT_EQ(s.stats().missed, 1u);
  EXPECT_EQ(s.take_missed().at(0).trajectory_id, "gone");
  EXPECT_EQ(s.stats().last_missed.back(), "gone");
}
