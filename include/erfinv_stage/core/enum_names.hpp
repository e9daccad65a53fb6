// An enum's values and their names in one table, read both ways: for parameters, messages and
// reports. An unknown name is an InvalidArgument that names the parameter and the allowed ones.
//   constexpr EnumName<NoiseMode> kNoiseModes[] = {{NoiseMode::Sampled, "sampled"}, ...};
//   name_of(kNoiseModes, mode);   value_of(kNoiseModes, "noise_mode", text);
#pragma once

#include <cstddef>
#include <string>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

template <class E, std::size_t N>
std::string name_of(const EnumName<E> (&names)[N], E value) {
  for (const EnumName<E>& n : names)
    if (n.value == value) return n.name;
  return "unknown(" + std::to_string(static_cast<int>(value)) + ")";
}

// Throws InvalidArgument: "<parameter> = '<name>' is invalid: must be a, b or c".
template <class E, std::size_t N>
E value_of(const EnumName<E> (&names)[N], const std::string& parameter, const std::string& name) {
  std::string allowed;
  for (std::size_t i = 0; i < N; ++i) {
    if (name == names[i].name) return names[i].value;
    allowed += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(names[i].name);
  }
  throw InvalidArgument(parameter, "'" + name + "'", "must be " + allowed);
}

}  // namespace erfinv_stage
