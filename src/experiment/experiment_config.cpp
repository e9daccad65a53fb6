#include "erfinv_stage/experiment/experiment_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/deconvolution/rl_options.hpp"

namespace erfinv_stage {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& option, const std::string& text) {
  std::vector<std::string> items;
  if (trim(text).empty()) throw std::invalid_argument(option + ": the list is empty");
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) items.push_back(trim(item));
  if (!text.empty() && text.back() == ',') items.push_back("");
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].empty())
      throw std::invalid_argument(option + ": item " + std::to_string(i + 1) + " of '" + text +
                                  "' is empty");
  return items;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void require_known(const std::string& what, const std::vector<std::string>& given,
                   const std::vector<std::string>& known) {
  if (given.empty()) throw std::invalid_argument(what + ": the list is empty");
  for (const auto& g : given)
    if (std::find(known.begin(), known.end(), g) == known.end())
      throw std::invalid_argument(what + ": unknown name '" + g + "' (known: " + joined(known) +
                                  ")");
}

void require_list(const std::string& what, const std::vector<double>& values, bool positive) {
  if (values.empty()) throw std::invalid_argument(what + ": the list is empty");
  for (double v : values) positive ? require_positive(what, v) : require_non_negative(what, v);
}

}  // namespace

std::vector<std::string> table_names() { return {"II", "III", "IV"}; }

std::vector<std::string> experiment_profile_names() {
  std::vector<std::string> names;
  for (const auto& n : profile_names())
    if (n != "table") names.push_back(n);
  names.push_back("recommend");
  return names;
}

std::vector<double> parse_number_list(const std::string& option, const std::string& text) {
  std::vector<double> values;
  for (const auto& item : split(option, text)) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0')
      throw std::invalid_argument(option + ": '" + item + "' is not a number");
    if (!std::isfinite(v))
      throw std::invalid_argument(option + ": '" + item + "' is not a finite number");
    values.push_back(v);
  }
  return values;
}

std::vector<std::string> parse_name_list(const std::string& option, const std::string& text) {
  std::vector<std::string> names = split(option, text);
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (names[i] == names[j])
        throw std::invalid_argument(option + ": '" + names[i] + "' is listed twice");
  return names;
}

void validate(const ExperimentConfig& c) {
  require_positive("px_per_mm", c.px_per_mm);
  require_positive("tau", c.tau);
  require_list("entry speed", c.entry_speeds, true);
  require_list("gamma", c.gammas, true);
  require_list("sigma", c.sigmas, false);
  require_positive("fixed gamma", c.fixed_gamma);
  require_positive("fixed entry speed", c.fixed_entry_speed);
  require_non_negative("fixed sigma", c.fixed_sigma);
  require_non_negative("lambda", c.lambda);
  require_at_least("iterations", c.iterations, 1);
  require_at_least("threads", c.threads, 0);
  require_known("profiles", c.profiles, experiment_profile_names());
  require_non_negative("a_max", c.limits.a_max);
  require_non_negative("v_max", c.limits.v_max);
  require_non_negative("v_min", c.limits.v_min);
  if (!c.scene_from_images) {
    RestorationModel m;
    m.scene = c.scene;
    validate(m);
  }
  // The experiment compares the two boundary models of docs/MATH.md §13.
  require_known("boundary", c.boundaries,
                {to_string(RlBoundary::Zero), to_string(RlBoundary::Symmetric)});
  require_known("tables", c.tables, table_names());
}

std::vector<Configuration> table_configurations(const ExperimentConfig& c) {
  std::vector<Configuration> rows;
  for (const auto& table : table_names()) {
    if (std::find(c.tables.begin(), c.tables.end(), table) == c.tables.end()) continue;
    if (table == "II")
      for (double v : c.entry_speeds) rows.push_back({table, c.fixed_gamma, v, c.fixed_sigma});
    if (table == "III")
      for (double g : c.gammas) rows.push_back({table, g, c.fixed_entry_speed, c.fixed_sigma});
    if (table == "IV")
      for (double s : c.sigmas) rows.push_back({table, c.fixed_gamma, c.fixed_entry_speed, s});
  }
  return rows;
}

}  // namespace erfinv_stage
