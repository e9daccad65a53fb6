#include "erfinv_stage/experiment/save_dir.hpp"

#include <algorithm>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace fs = std::filesystem;

namespace {

// `inner` lies within `outer` (both normalised): outer's components are inner's prefix.
bool within(const fs::path& inner, const fs::path& outer) {
  auto o = outer.begin(), i = inner.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // the trailing "" of "/a/b/"
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

}  // namespace

fs::path confine_save_dir(const std::string& root, const std::string& requested) {
  const std::string shown = "'" + requested + "'";
  if (root.empty())
    throw InvalidArgument("save_dir", shown, "saving is off: the coordinator's save_root is empty");
  if (requested.empty()) throw InvalidArgument("save_dir", shown, "must not be empty");
  const fs::path req(requested);
  for (const fs::path& part : req)
    if (part == "..")
      throw InvalidArgument("save_dir", shown, "must not contain '..' (save_root '" + root + "')");
  // The root as it resolves now (symlinks in it are the lab's choice), and the request on it.
  const fs::path base = fs::weakly_canonical(fs::absolute(root));
  const fs::path lexical = (req.is_absolute() ? req : base / req).lexically_normal();
  // weakly_canonical follows every symlink of the part that exists: a link out of the root shows.
  const fs::path resolved = fs::weakly_canonical(lexical);
  if (!within(lexical, base) || !within(resolved, base))
    throw InvalidArgument("save_dir", shown,
                          "must lie within save_root '" + base.string() + "' (it resolves to '" +
                              resolved.string() + "')");
  return resolved;
}

}  // namespace erfinv_stage
