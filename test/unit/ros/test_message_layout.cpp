// MessageLayout: a serialized message's length prefixes are checked against the bytes left
// before roscpp's deserialiser allocates (fuzz_ros_messages: a 29-byte JointState asked for
// ~27 GB). The layout comes from each type's own definition text, so the test checks it against
// roscpp's own serializer on every message type the nodelets take.
#include <gtest/gtest.h>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Trigger.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/message_layout.hpp"
#include "erfinv_stage/ros/messages.hpp"

namespace erfinv_stage {
namespace {

template <class M>
std::vector<std::uint8_t> bytes_of(const M& m) {
  std::vector<std::uint8_t> b(ros::serialization::serializationLength(m));
  ros::serialization::OStream s(b.data(), static_cast<std::uint32_t>(b.size()));
  ros::serialization::serialize(s, m);
  return b;
}

// A filled message of each kind: every array and string non-empty.
sensor_msgs::JointState joint_state() {
  sensor_msgs::JointState m;
  m.header.frame_id = "stage_base";
  m.name = {"carriage", "x"};
  m.position = {1.5, 2.5};
  m.velocity = {0.1};
  return m;
}

StageTrajectory trajectory() {
  StageTrajectory m;
  m.trajectory_id = "t1";
  m.t = {0, 0.1, 0.2};
  m.x = {0, 1, 2};
  m.v = {10, 10, 10};
  m.a = {0, 0, 0};
  return m;
}

CaptureActionGoal capture_goal() {
  CaptureActionGoal m;
  m.goal_id.id = "g";
  m.goal.spec.profile = "erfinv";
  m.goal.spec.rtd_table_y = {-1, 0, 1};
  m.goal.save_dir = "run1";
  return m;
}

sensor_msgs::Image image() {
  sensor_msgs::Image m;
  m.encoding = "mono8";
  m.width = 3, m.height = 2, m.step = 3;
  m.data.assign(6, 7);
  return m;
}

diagnostic_msgs::DiagnosticArray diagnostics() {  // nested arrays of messages of strings
  diagnostic_msgs::DiagnosticArray m;
  m.status.resize(2);
  m.status[0].name = "a";
  m.status[1].values.resize(3);
  m.status[1].values[2].key = "k";
  return m;
}

// The smallest size is a default message's size; every filled message deserialises unchanged.
template <class M>
void expect_layout_matches(const M& filled) {
  SCOPED_TRACE(ros::message_traits::datatype<M>());
  const MessageLayout& layout = MessageLayout::of<M>();
  EXPECT_EQ(layout.min_size(), ros::serialization::serializationLength(M()));
  const std::vector<std::uint8_t> b = bytes_of(filled);
  M back;
  ASSERT_NO_THROW(deserialize_bounded(b.data(), b.size(), back));
  EXPECT_EQ(bytes_of(back), b);
  // Every truncation is refused by the check itself, never by an overrun in roscpp after it.
  for (std::size_t n = 0; n < b.size(); ++n) {
    M cut;
    EXPECT_THROW(deserialize_bounded(b.data(), n, cut), InvalidArgument) << n << " bytes";
  }
}

TEST(MessageLayout, MatchesRoscppOnEveryMessageTheNodeletsTake) {
  expect_layout_matches(joint_state());
  expect_layout_matches(trajectory());
  expect_layout_matches(capture_goal());
  PlanCapture::Request plan;
  plan.spec.profile = "dwell";
  plan.spec.rtd_table_value = {1, 2};
  expect_layout_matches(plan);
  MoveTo::Request move;
  move.position = 3;
  expect_layout_matches(move);
  PSF psf;
  psf.kernel = {0.25, 0.5, 0.25};
  psf.width = 3, psf.height = 1;
  psf.source = PSF::SOURCE_EXECUTED;
  psf.trajectory_id = "t1";
  expect_layout_matches(psf);
  ExposureEvent ev;
  ev.trajectory_id = "t1";
  expect_layout_matches(ev);
  expect_layout_matches(image());
  expect_layout_matches(diagnostics());
  expect_layout_matches(std_srvs::Trigger::Request());
}

// The fuzzer's input (its kind byte dropped): a 28-byte JointState whose name[] length prefix
// is 0x3300502f. Plain roscpp resized a vector<string> to 855 M elements (27 GB).
TEST(MessageLayout, FuzzFindingJointStateLengthPrefixIsRefused) {
  const std::vector<std::uint8_t> crash = {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x2f, 0x50,
                                           0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x2f, 0x50, 0x00, 0x33,
                                           0xf7, 0x01, 0x00, 0x20, 0x00, 0x00, 0x02, 0x00};
  sensor_msgs::JointState m;
  try {
    deserialize_bounded(crash.data(), crash.size(), m);
    ADD_FAILURE() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "sensor_msgs/JointState.name length") << e.what();
    EXPECT_EQ(e.value(), 855658543.0);
    EXPECT_EQ(e.nearest_feasible(), 2.0) << e.what();  // 8 bytes left, 4 per string at least
  }
  EXPECT_TRUE(m.name.empty());
}

// A float64[] prefix of 1e6 in a 44-byte message: refused by the check, naming the field, the
// prefix and what the bytes allow (plain roscpp resizes to 8 MB first, then overruns).
TEST(MessageLayout, ArrayPrefixBeyondTheBytesNamesFieldAndBound) {
  sensor_msgs::JointState js;
  js.position = {1, 2, 3};
  std::vector<std::uint8_t> b = bytes_of(js);
  const std::size_t prefix = 16 + 4;  // header (seq, stamp, empty frame_id), empty name[]
  std::uint32_t n;
  std::memcpy(&n, b.data() + prefix, 4);
  ASSERT_EQ(n, 3u);
  n = 1000000;
  std::memcpy(b.data() + prefix, &n, 4);
  sensor_msgs::JointState m;
  try {
    deserialize_bounded(b.data(), b.size(), m);
    ADD_FAILURE() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "sensor_msgs/JointState.position length") << e.what();
    EXPECT_EQ(e.value(), 1e6);
    EXPECT_EQ(e.nearest_feasible(), 4.0) << e.what();  // 32 bytes left: 24 + velocity, effort
  }
}

// Random byte flips of valid messages: the check refuses or the message deserialises; roscpp
// never overruns after the check passed, and nothing allocates beyond 8x the bytes.
TEST(MessageLayout, RandomCorruptionIsRefusedOrDecoded) {
  std::mt19937 rng(13);
  const std::vector<std::uint8_t> good = bytes_of(capture_goal());
  int refused = 0, decoded = 0;
  for (int i = 0; i < 3000; ++i) {
    std::vector<std::uint8_t> b = good;
    for (int k = 0; k < 3; ++k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    CaptureActionGoal m;
    try {
      deserialize_bounded(b.data(), b.size(), m);
      ++decoded;
      EXPECT_LE(m.goal.spec.rtd_table_y.size() * 8, b.size());
    } catch (const InvalidArgument&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(decoded, 0);
}

}  // namespace
}  // namespace erfinv_stage
