#include "erfinv_stage/ros/message_layout.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

constexpr std::size_t kVariable = std::numeric_limits<std::size_t>::max();

// Wire size of a primitive; 0 for string (length-prefixed), kVariable for a non-primitive.
std::size_t primitive_size(const std::string& t) {
  static const std::map<std::string, std::size_t> sizes = {
      {"bool", 1},    {"int8", 1},     {"uint8", 1},   {"byte", 1},    {"char", 1},
      {"int16", 2},   {"uint16", 2},   {"int32", 4},   {"uint32", 4},  {"float32", 4},
      {"int64", 8},   {"uint64", 8},   {"float64", 8}, {"time", 8},    {"duration", 8},
      {"string", 0}};
  const auto it = sizes.find(t);
  return it == sizes.end() ? kVariable : it->second;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::string package_of(const std::string& datatype) {
  const auto slash = datatype.find('/');
  return slash == std::string::npos ? "" : datatype.substr(0, slash);
}

}  // namespace

struct MessageLayout::Impl {
  struct Field {
    std::string name;
    std::string type;       // primitive name, or the resolved "pkg/Type"
    std::size_t prim = 0;   // primitive_size(type)
    bool array = false;
    std::size_t length = 0;  // fixed array length; 0 with array = variable length
  };
  struct Type {
    std::vector<Field> fields;
    std::size_t fixed = kVariable;  // wire size when every field has a fixed size
    std::size_t min = 0;            // smallest wire size
  };
  std::map<std::string, Type> types;
  std::string root;

  const Type& type(const std::string& name) const { return types.at(name); }

  // Fixed and minimum sizes, children first (ROS message types are acyclic).
  void size_up(const std::string& name, int depth) {
    Type& t = types.at(name);
    if (t.min != 0 || t.fixed != kVariable) return;
    if (depth > 64)
      throw InvalidArgument("message definition of " + root, std::string("nesting"), "deeper than 64 levels");
    std::size_t fixed = 0, min = 0;
    bool all_fixed = true;
    for (const Field& f : t.fields) {
      std::size_t one_fixed, one_min;
      if (f.prim == 0) {
        one_fixed = kVariable, one_min = 4;
      } else if (f.prim != kVariable) {
        one_fixed = one_min = f.prim;
      } else {
        size_up(f.type, depth + 1);
        one_fixed = types.at(f.type).fixed, one_min = types.at(f.type).min;
      }
      if (f.array && f.length == 0) {
        all_fixed = false;
        min += 4;
        continue;
      }
      const std::size_t n = f.array ? f.length : 1;
      if (one_fixed == kVariable) all_fixed = false;
      else fixed += n * one_fixed;
      min += n * one_min;
    }
    t.fixed = all_fixed ? fixed : kVariable;
    t.min = min;
  }
};

MessageLayout::MessageLayout(const std::string& datatype, const std::string& definition)
    : impl_(std::make_unique<Impl>()) {
  impl_->root = datatype;
  // Sections: the root type's fields, then "MSG: pkg/Type" blocks after a line of '='.
  std::vector<std::pair<std::string, std::vector<std::string>>> sections{{datatype, {}}};
  std::istringstream in(definition);
  for (std::string line; std::getline(in, line);) {
    const std::string l = trim(line);
    if (l.size() >= 3 && l.find_first_not_of('=') == std::string::npos) continue;
    if (l.rfind("MSG:", 0) == 0) {
      sections.push_back({trim(l.substr(4)), {}});
      continue;
    }
    // A constant ("int32 X=1", "string S=a#b") has its '=' before any '#'.
    const auto mark = l.find_first_of("#=");
    if (mark != std::string::npos && l[mark] == '=') continue;
    const std::string field = trim(l.substr(0, mark));
    if (!field.empty()) sections.back().second.push_back(field);
  }
  for (const auto& [name, lines] : sections) {
    Impl::Type t;
    const std::string pkg = package_of(name);
    for (const std::string& l : lines) {
      std::istringstream words(l);
      std::string type, fname;
      words >> type >> fname;
      Impl::Field f;
      f.name = fname;
      const auto bracket = type.find('[');
      if (bracket != std::string::npos) {
        f.array = true;
        const std::string n = type.substr(bracket + 1, type.find(']') - bracket - 1);
        f.length = n.empty() ? 0 : std::stoul(n);
        type = type.substr(0, bracket);
      }
      f.prim = primitive_size(type);
      if (f.prim == kVariable) {
        if (type == "Header") type = "std_msgs/Header";
        else if (type.find('/') == std::string::npos) type = pkg + "/" + type;
      }
      f.type = type;
      t.fields.push_back(f);
    }
    impl_->types[name] = std::move(t);
  }
  // Resolve: an unqualified type may also live in another package's section of the same name.
  for (auto& [name, t] : impl_->types)
    for (Impl::Field& f : t.fields) {
      if (f.prim != kVariable || impl_->types.count(f.type)) continue;
      const std::string base = f.type.substr(f.type.find('/') + 1);
      for (const auto& [other, ignored] : impl_->types)
        if (other.substr(other.find('/') + 1) == base) f.type = other;
      if (!impl_->types.count(f.type))
        throw InvalidArgument("message definition of " + datatype, f.type,
                              "field " + f.name + " has a type the definition does not hold");
    }
  impl_->size_up(datatype, 0);
}

MessageLayout::~MessageLayout() = default;
MessageLayout::MessageLayout(MessageLayout&&) noexcept = default;

std::size_t MessageLayout::min_size() const { return impl_->type(impl_->root).min; }

void MessageLayout::check(const std::uint8_t* data, std::size_t size) const {
  if (size > std::numeric_limits<std::uint32_t>::max())
    throw InvalidArgument(impl_->root + " size", static_cast<double>(size),
                          "must be < 4 GiB (ROS 1 serialization lengths are uint32)");
  std::size_t pos = 0;
  const auto need = [&](const std::string& what, std::size_t n) {
    if (n > size - pos)
      throw InvalidArgument(what, static_cast<double>(n),
                            "bytes are needed but only " + std::to_string(size - pos) +
                                " are left of the " + std::to_string(size) + "-byte " +
                                impl_->root);
  };
  const auto length = [&](const std::string& what) {
    need(what + " length prefix", 4);
    std::uint32_t n;
    std::memcpy(&n, data + pos, 4);
    pos += 4;
    return static_cast<std::size_t>(n);
  };
  // Walks one value of `type`; the recursion depth is the (acyclic) nesting depth.
  const std::function<void(const std::string&, const std::string&)> walk =
      [&](const std::string& path, const std::string& type_name) {
        const Impl::Type& t = impl_->type(type_name);
        if (t.fixed != kVariable) {
          need(path, t.fixed);
          pos += t.fixed;
          return;
        }
        for (const Impl::Field& f : t.fields) {
          const std::string where = path + "." + f.name;
          const std::size_t one_fixed = f.prim == 0          ? kVariable
                                        : f.prim != kVariable ? f.prim
                                                              : impl_->type(f.type).fixed;
          std::size_t n = 1;
          if (f.array && f.length > 0) n = f.length;
          if (f.array && f.length == 0) {
            n = length(where);
            const std::size_t one_min =
                f.prim == 0 ? 4 : f.prim != kVariable ? f.prim : impl_->type(f.type).min;
            const std::size_t most = (size - pos) / std::max<std::size_t>(1, one_min);
            if (n > most)
              throw InvalidArgument(
                  where + " length", static_cast<double>(n),
                  "must be <= " + std::to_string(most) + ": the " + std::to_string(size - pos) +
                      " bytes left of the " + std::to_string(size) + "-byte " + impl_->root +
                      " hold at most that many " + f.type + " (" +
                      std::to_string(std::max<std::size_t>(1, one_min)) + " bytes or more each)",
                  static_cast<double>(most));
          }
          if (one_fixed != kVariable) {
            need(where, n * one_fixed);
            pos += n * one_fixed;
            continue;
          }
          for (std::size_t k = 0; k < n; ++k) {
            if (f.prim == 0) {
              const std::size_t len = length(where);
              need(where, len);
              pos += len;
            } else {
              walk(where, f.type);
            }
          }
        }
      };
  walk(impl_->root, impl_->root);
}

}  // namespace erfinv_stage
