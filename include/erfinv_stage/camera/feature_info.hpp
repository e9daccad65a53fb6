// A GenICam feature as a camera describes it (read from its XML and registers), and the checks
// of a wanted value against it: an error names the feature, the value and what the camera
// allows, so a user can fix config/aravis_camera.yaml without the camera's manual.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace erfinv_stage {

struct FeatureInfo {
  enum class Kind { kMissing, kEnumeration, kInteger, kFloat, kBoolean, kCommand, kString, kOther };
  std::string name;
  Kind kind = Kind::kMissing;
  bool writable = false;              // writable now (GenICam access can depend on other features)
  std::vector<std::string> entries;   // enumeration: the entries available now
  double min = NAN, max = NAN;        // integer, float
  double increment = NAN;             // integer (1 when the camera gives none); float: NaN if none
  std::string unit;                   // float, when the camera gives one
};

// "one of Mono8, Mono16", "[10, 1e+07] us", "[0, 512] in steps of 4", "no feature Gain", ...
std::string describe_allowed(const FeatureInfo& feature);

// Throw InvalidArgument("camera feature <name>", value, "the camera allows ...") when the feature
// is missing, not writable, of another kind, or refuses the value.
void check_enumeration(const FeatureInfo& feature, const std::string& value);
void check_integer(const FeatureInfo& feature, std::int64_t value);
void check_float(const FeatureInfo& feature, double value);
// Integer or float, whichever the feature is (Gain is a float on one camera, GainRaw an integer
// on another).
void check_number(const FeatureInfo& feature, double value);

}  // namespace erfinv_stage
