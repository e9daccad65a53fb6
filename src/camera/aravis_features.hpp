// Reading a GenICam feature's description (kind, access, entries, bounds) from an Aravis
// device: what feature_info.hpp checks wanted values against. Internal to the camera component.
#pragma once

#include <arv.h>

#include <initializer_list>
#include <string>

#include "erfinv_stage/camera/feature_info.hpp"

namespace erfinv_stage {

std::string or_empty(const char* s);
// kMissing when the device has no such feature (or does not implement it).
FeatureInfo read_feature(ArvDevice* device, const std::string& name);
// The first of `names` the device has (ExposureTime or ExposureTimeAbs, ...); kMissing, named
// after the first, when it has none.
FeatureInfo first_feature(ArvDevice* device, std::initializer_list<const char*> names);

}  // namespace erfinv_stage
