// What every command-line tool shares: parsing the options, failing with one line, and JSON
// values. A tool's main is
//   int main(int argc, char** argv) {
//     return tool::main("erfinv_plan", [&] {
//       ...
//       if (!tool::parse(argc, argv, options, vm)) return 0;  // --help was printed
//       ...
//       return 0;
//     });
//   }
// Exit status: 0 done (also after --help); 2 a usage error (a bad option or option value:
// boost::program_options errors and tool::UsageError); 1 any other error. Every error is one
// line on stderr, "<tool>: <what>", a usage error ending in "(see --help)".
#pragma once

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace erfinv_stage {
namespace tool {

namespace po = boost::program_options;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses the command line into vm and notifies it. With --help prints `usage` (when given) and
// the options and returns false: the tool then exits 0.
inline bool parse(int argc, char** argv, const po::options_description& options,
                  po::variables_map& vm,
                  const po::positional_options_description& positional = {},
                  const std::string& usage = "") {
  try {
    po::store(po::command_line_parser(argc, argv).options(options).positional(positional).run(),
              vm);
    if (vm.count("help")) {
      if (!usage.empty()) std::cout << usage << "\n";
      std::cout << options << "\n";
      return false;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  return true;
}

// Runs f; an exception of type E (any error by default) becomes a UsageError: for option
// values and inputs that are checked after parse().
template <class E = std::exception, class F>
auto as_usage(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const UsageError&) {
    throw;
  } catch (const E& e) {
    throw UsageError(e.what());
  }
}

inline int main(const char* name, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << name << ": " << e.what() << " (see --help)\n";
    return 2;
  } catch (const po::error& e) {
    std::cerr << name << ": " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 1;
  }
}

// A number with `precision` significant digits; null when it is not finite (JSON has no NaN).
inline std::string json_number(double v, int precision = 12) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

// A quoted, escaped JSON string (nlohmann::json's escaping; invalid UTF-8 is replaced).
inline std::string json_string(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace tool
}  // namespace erfinv_stage
