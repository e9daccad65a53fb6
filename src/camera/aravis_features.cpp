#include "aravis_features.hpp"

namespace erfinv_stage {

std::string or_empty(const char* s) { return s ? s : ""; }

FeatureInfo read_feature(ArvDevice* device, const std::string& name) {
  FeatureInfo f;
  f.name = name;
  ArvGcNode* node = arv_device_get_feature(device, name.c_str());
  if (!node || !ARV_IS_GC_FEATURE_NODE(node)) return f;
  ArvGcFeatureNode* fnode = ARV_GC_FEATURE_NODE(node);
  GError* error = nullptr;
  const bool implemented = arv_gc_feature_node_is_implemented(fnode, &error);
  if (error) g_clear_error(&error);
  if (!implemented) return f;
  const bool available = arv_gc_feature_node_is_available(fnode, &error);
  if (error) g_clear_error(&error);
  const ArvGcAccessMode mode = arv_gc_feature_node_get_actual_access_mode(fnode);
  f.writable = available && (mode == ARV_GC_ACCESS_MODE_RW || mode == ARV_GC_ACCESS_MODE_WO);
  if (ARV_IS_GC_ENUMERATION(node)) {
    f.kind = FeatureInfo::Kind::kEnumeration;
    guint n = 0;
    const char** values =
        arv_gc_enumeration_dup_available_string_values(ARV_GC_ENUMERATION(node), &n, &error);
    if (error) g_clear_error(&error);
    for (guint i = 0; values && i < n; ++i) f.entries.push_back(values[i]);
    g_free(values);
  } else if (ARV_IS_GC_INTEGER(node) && !ARV_IS_GC_FLOAT(node)) {
    f.kind = FeatureInfo::Kind::kInteger;
    ArvGcInteger* i = ARV_GC_INTEGER(node);
    f.min = static_cast<double>(arv_gc_integer_get_min(i, &error));
    if (error) g_clear_error(&error);
    f.max = static_cast<double>(arv_gc_integer_get_max(i, &error));
    if (error) g_clear_error(&error);
    f.increment = static_cast<double>(arv_gc_integer_get_inc(i, &error));
    if (error || !(f.increment >= 1)) f.increment = 1;
    if (error) g_clear_error(&error);
    f.unit = or_empty(arv_gc_integer_get_unit(i));
  } else if (ARV_IS_GC_FLOAT(node)) {
    f.kind = FeatureInfo::Kind::kFloat;
    ArvGcFloat* x = ARV_GC_FLOAT(node);
    f.min = arv_gc_float_get_min(x, &error);
    if (error) g_clear_error(&error);
    f.max = arv_gc_float_get_max(x, &error);
    if (error) g_clear_error(&error);
    f.unit = or_empty(arv_gc_float_get_unit(x));
  } else if (ARV_IS_GC_BOOLEAN(node)) {
    f.kind = FeatureInfo::Kind::kBoolean;
  } else if (ARV_IS_GC_COMMAND(node)) {
    f.kind = FeatureInfo::Kind::kCommand;
  } else if (ARV_IS_GC_STRING(node)) {
    f.kind = FeatureInfo::Kind::kString;
  } else {
    f.kind = FeatureInfo::Kind::kOther;
  }
  return f;
}

FeatureInfo first_feature(ArvDevice* device, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    FeatureInfo f = read_feature(device, n);
    if (f.kind != FeatureInfo::Kind::kMissing) return f;
  }
  FeatureInfo none;
  none.name = *names.begin();
  return none;
}

}  // namespace erfinv_stage
