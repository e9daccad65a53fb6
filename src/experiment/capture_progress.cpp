#include "erfinv_stage/experiment/capture_progress.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/enum_names.hpp"

namespace erfinv_stage {
namespace {

constexpr double kMoveBegin = 0.05, kMoveEnd = 0.60;
constexpr EnumName<CapturePhase> kPhases[] = {
    {CapturePhase::Planning, "planning"},     {CapturePhase::Positioning, "positioning"},
    {CapturePhase::Moving, "moving"},         {CapturePhase::Exposing, "exposing"},
    {CapturePhase::Estimating, "estimating"}, {CapturePhase::Deblurring, "deblurring"},
    {CapturePhase::Comparing, "comparing"},   {CapturePhase::Done, "done"}};

}  // namespace

std::string to_string(CapturePhase phase) { return name_of(kPhases, phase); }

CaptureProgress capture_progress(CapturePhase phase) {
  switch (phase) {
    case CapturePhase::Planning: return {phase, 0.0};
    case CapturePhase::Positioning: return {phase, 0.02};
    case CapturePhase::Moving: return {phase, kMoveBegin};
    case CapturePhase::Exposing: return {phase, 0.62};
    case CapturePhase::Estimating: return {phase, 0.70};
    case CapturePhase::Deblurring: return {phase, 0.80};
    case CapturePhase::Comparing: return {phase, 0.90};
    case CapturePhase::Done: return {phase, 1.0};
  }
  return {phase, 0.0};
}

CaptureProgress move_progress(double move_fraction, bool exposing) {
  const double f = std::isnan(move_fraction) ? 0.0 : std::clamp(move_fraction, 0.0, 1.0);
  return {exposing ? CapturePhase::Exposing : CapturePhase::Moving,
          kMoveBegin + (kMoveEnd - kMoveBegin) * f};
}

}  // namespace erfinv_stage
