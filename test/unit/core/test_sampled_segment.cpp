// SampledSegment: a move known by its samples (the executed motion) as a trajectory segment.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/sampled_segment.hpp"

namespace erfinv_stage {
namespace {

std::vector<TrajectoryState> ramp() {  // 0 .. 2 mm over 0 .. 1 s, then a rest to 1.5 s
  return {{0.0, 0.0, 2.0, 0.0}, {0.5, 1.0, 2.0, 0.0}, {1.0, 2.0, 2.0, 0.0}, {1.5, 2.0, 0.0, 0.0}};
}

TEST(SampledSegment, InterpolatesLinearlyAndClampsOutside) {
  const SampledSegment s(ramp());
  EXPECT_DOUBLE_EQ(s.t_begin(), 0.0);
  EXPECT_DOUBLE_EQ(s.t_end(), 1.5);
  EXPECT_EQ(s.direction(), 1);
  EXPECT_DOUBLE_EQ(s.state(0.25).x, 0.5);
  EXPECT_DOUBLE_EQ(s.state(1.25).v, 1.0);
  EXPECT_DOUBLE_EQ(s.state(-1.0).x, 0.0);
  EXPECT_DOUBLE_EQ(s.state(9.0).x, 2.0);
  EXPECT_DOUBLE_EQ(s.time_at(1.5), 0.75);
  EXPECT_DOUBLE_EQ(s.time_at(-3.0), 0.0);
}

TEST(SampledSegment, DecreasingMovesAndRests) {
  std::vector<TrajectoryState> down = {{0.0, 5.0, -1, 0}, {1.0, 4.0, -1, 0}, {2.0, 2.0, -2, 0}};
  const SampledSegment s(down);
  EXPECT_EQ(s.direction(), -1);
  EXPECT_DOUBLE_EQ(s.time_at(3.0), 1.5);
  const SampledSegment rest({{0.0, 1.0, 0, 0}, {1.0, 1.0, 0, 0}});
  EXPECT_EQ(rest.direction(), 0);
  EXPECT_DOUBLE_EQ(rest.time_at(1.0), 0.0);
}

TEST(SampledSegment, RefusesWhatItCannotInvert) {
  EXPECT_THROW(SampledSegment({{0.0, 0.0, 0, 0}}), InvalidArgument);
  EXPECT_THROW(SampledSegment({{0.0, 0.0, 0, 0}, {0.0, 1.0, 0, 0}}), InvalidArgument);  // t repeats
  EXPECT_THROW(SampledSegment({{0.0, 0.0, 0, 0}, {1.0, 2.0, 0, 0}, {2.0, 1.0, 0, 0}}), InvalidArgument);
  EXPECT_THROW(SampledSegment({{0.0, 0.0, 0, 0}, {1.0, NAN, 0, 0}}), InvalidArgument);
  try {
    SampledSegment({{0.0, 0.0, 0, 0}, {1.0, 2.0, 0, 0}, {2.0, 1.0, 0, 0}});
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("monotone"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace erfinv_stage
