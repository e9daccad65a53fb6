// Shared by the libFuzzer targets (fuzz/*.cpp, built with -DERFINV_FUZZ=ON by scripts/fuzz):
// numbers drawn from the fuzzer's bytes, and the one rule of every target: a bad input may be
// refused with InvalidArgument or std::runtime_error (what a tool or nodelet reports), any other
// exception (bad_alloc, logic_error, out_of_range, cv::Exception) is a finding and aborts.
#pragma once

#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <stdexcept>
#include <fstream>
#include <string>
#include <vector>

namespace erfinv_stage::fuzz {

// A double that is usually near `typical` (scaled by up to 1e3 either way, either sign) and
// sometimes anything: 0, +-inf, NaN, huge, tiny, or raw bits.
inline double number(FuzzedDataProvider& in, double typical) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return in.ConsumeFloatingPoint<double>();  // any finite double
    case 1: {
      const double special[] = {0.0, -0.0, INFINITY, -INFINITY, NAN, 1e300, -1e300, 1e-300,
                                std::numeric_limits<double>::denorm_min(), 1e9, -1e9};
      return special[in.ConsumeIntegralInRange<int>(0, 10)];
    }
    default: {
      const double scale = std::pow(10.0, in.ConsumeFloatingPointInRange<double>(-3, 3));
      return (in.ConsumeBool() ? 1 : -1) * typical * scale;
    }
  }
}

// Runs `body`; a refusal is fine, anything else aborts with the exception's text.
template <class F>
void expect_refusal_only(F&& body) {
  try {
    body();
  } catch (const std::invalid_argument&) {  // InvalidArgument
  } catch (const std::runtime_error&) {     // files, images
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finding: unexpected exception: %s\n", e.what());
    std::abort();
  }
}

// The seeds a target writes for scripts/fuzz (ERFINV_FUZZ_WRITE_SEEDS=<dir>): valid inputs
// from which the fuzzer mutates, so that it need not rediscover each format's framing.
inline const char* seed_dir() { return std::getenv("ERFINV_FUZZ_WRITE_SEEDS"); }
inline void write_seed(const std::string& name, std::uint8_t kind, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(std::string(seed_dir()) + "/" + name, std::ios::binary);
  f.put(static_cast<char>(kind));
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace erfinv_stage::fuzz
