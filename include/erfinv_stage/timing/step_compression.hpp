// Compression of a step schedule into (interval, count, add) segments, the form of Klipper's
// queue_step, so that a pulse-generator microcontroller could stream it:
//   step j of a segment (j = 0 .. count-1) fires at  last + (j+1) * interval + add * j(j+1)/2
// in integer ticks, where `last` is the previous step's tick (the schedule's t_begin for the
// first), and each segment keeps one direction.
//
// Error bound: SYMMETRIC. Every decompressed step lies within +-max_error of its exact time
// (default 1 us), and no decompressed interval is shorter than the drive's minimum step interval
// (rounded down to a whole tick), so the compressed stream keeps the drive's rules too. Symmetric
// (not Klipper's early-only) because the exact times are already certified to 10 ns and the PSF
// cares about the RMS timing error, not its sign.
#pragma once

#include <cstdint>
#include <vector>

#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

struct CompressionConfig {
  double max_error = 1e-6;  // s, bound on |decompressed - exact| for every step
  double tick = 1e-9;       // s, the stream's clock period
  std::uint32_t max_count = 65535;  // steps per segment (Klipper: uint16)
};

struct StepSegment {
  std::int64_t interval = 0;  // ticks to the first step
  std::uint32_t count = 0;
  std::int64_t add = 0;       // ticks added to the interval after each step
  std::int8_t dir = 1;
};

struct CompressedSchedule {
  CompressionConfig config;
  double t_begin = 0;  // s: tick 0
  std::vector<StepSegment> segments;
  std::size_t steps = 0;
  double max_abs_error = 0;  // s, measured over every step while compressing
  // Steps per segment (each segment is one queue_step message).
  double ratio() const { return segments.empty() ? 0.0 : double(steps) / segments.size(); }
};

// Throws InvalidArgument for a bad config (max_error < tick, tick <= 0) and for ticks beyond
// 2^53 (kMaxExactTicks: a step time, max_error or the drive's step interval), naming it.
CompressedSchedule compress_steps(const StepSchedule& schedule,
                                  const CompressionConfig& config = CompressionConfig{});

struct DecompressedSteps {
  std::vector<double> t;         // s
  std::vector<std::int8_t> dir;
  std::vector<std::int64_t> ticks;
};
DecompressedSteps decompress_steps(const CompressedSchedule& compressed);

}  // namespace erfinv_stage
