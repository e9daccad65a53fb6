// The coordinator's feedback: phase names as the action documents them, and a fraction that
// never goes back through a capture's phases (the move's share in proportion to the move).
#include "erfinv_stage/experiment/capture_progress.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace erfinv_stage {
namespace {

TEST(CaptureProgress, PhaseNames) {
  EXPECT_EQ(to_string(CapturePhase::Planning), "planning");
  EXPECT_EQ(to_string(CapturePhase::Positioning), "positioning");
  EXPECT_EQ(to_string(CapturePhase::Moving), "moving");
  EXPECT_EQ(to_string(CapturePhase::Exposing), "exposing");
  EXPECT_EQ(to_string(CapturePhase::Estimating), "estimating");
  EXPECT_EQ(to_string(CapturePhase::Deblurring), "deblurring");
  EXPECT_EQ(to_string(CapturePhase::Comparing), "comparing");
  EXPECT_EQ(to_string(CapturePhase::Done), "done");
}

TEST(CaptureProgress, FractionNeverGoesBackThroughACapture) {
  std::vector<CaptureProgress> seen{capture_progress(CapturePhase::Planning),
                                    capture_progress(CapturePhase::Positioning),
                                    capture_progress(CapturePhase::Moving)};
  for (int i = 0; i <= 20; ++i) seen.push_back(move_progress(i / 20.0, i >= 8 && i <= 12));
  for (CapturePhase p : {CapturePhase::Exposing, CapturePhase::Estimating, CapturePhase::Deblurring,
                         CapturePhase::Comparing, CapturePhase::Done})
    seen.push_back(capture_progress(p));
  EXPECT_EQ(seen.front().fraction, 0.0);
  EXPECT_EQ(seen.back().fraction, 1.0);
  for (std::size_t i = 1; i < seen.size(); ++i)
    EXPECT_LE(seen[i - 1].fraction, seen[i].fraction)
        << to_string(seen[i - 1].phase) << " -> " << to_string(seen[i].phase) << " at " << i;
}

TEST(CaptureProgress, TheMoveSharesItsSpanInProportion) {
  EXPECT_DOUBLE_EQ(move_progress(0.0, false).fraction, capture_progress(CapturePhase::Moving).fraction);
  EXPECT_DOUBLE_EQ(move_progress(0.5, false).fraction, 0.05 + 0.55 * 0.5);
  EXPECT_DOUBLE_EQ(move_progress(1.0, true).fraction, 0.60);
  EXPECT_EQ(move_progress(0.5, true).phase, CapturePhase::Exposing);
  EXPECT_EQ(move_progress(0.5, false).phase, CapturePhase::Moving);
  // Out-of-range or NaN move fractions stay inside the move's span.
  EXPECT_DOUBLE_EQ(move_progress(-1.0, false).fraction, 0.05);
  EXPECT_DOUBLE_EQ(move_progress(7.0, false).fraction, 0.60);
  EXPECT_DOUBLE_EQ(move_progress(NAN, false).fraction, 0.05);
}

}  // namespace
}  // namespace erfinv_stage
