#include "erfinv_stage/motion/translation_tracker.hpp"

#include "erfinv_stage/core/enum_names.hpp"

#include "klt_translation_tracker.hpp"
#include "template_translation_tracker.hpp"

namespace erfinv_stage {

namespace {
constexpr EnumName<TrackingMethod> kMethods[] = {{TrackingMethod::Template, "template"},
                                                 {TrackingMethod::Klt, "klt"}};
}  // namespace

std::string to_string(TrackingMethod method) { return name_of(kMethods, method); }

TrackingMethod tracking_method_from_string(const std::string& name) {
  return value_of(kMethods, "method", name);
}

std::unique_ptr<TranslationTracker> make_translation_tracker(const TrackerOptions& options) {
  if (options.method == TrackingMethod::Klt) return std::make_unique<KltTranslationTracker>(options);
  return std::make_unique<TemplateTranslationTracker>(options);
}

}  // namespace erfinv_stage
