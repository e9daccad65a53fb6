#include "erfinv_stage/motion/translation_tracker.hpp"

#include <stdexcept>

#include "klt_translation_tracker.hpp"
#include "template_translation_tracker.hpp"

namespace erfinv_stage {

std::string to_string(TrackingMethod method) {
  return method == TrackingMethod::Klt ? "klt" : "template";
}

TrackingMethod tracking_method_from_string(const std::string& name) {
  if (name == "template") return TrackingMethod::Template;
  if (name == "klt") return TrackingMethod::Klt;
  throw std::invalid_argument("tracking method '" + name + "' is unknown: use template or klt");
}

std::unique_ptr<TranslationTracker> make_translation_tracker(const TrackerOptions& options) {
  if (options.method == TrackingMethod::Klt) return std::make_unique<KltTranslationTracker>(options);
  return std::make_unique<TemplateTranslationTracker>(options);
}

}  // namespace erfinv_stage
