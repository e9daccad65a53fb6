#include "opencv_codecs.hpp"

#include <dlfcn.h>

#include <stdexcept>

namespace erfinv_stage {
namespace opencv_codecs {
namespace {

// The plugin's file name (CMake passes the target's), looked for first in the folder this
// library was loaded from (devel, install or build tree alike), then on the loader's path.
const Api* load() {
  const std::string name = ERFINV_OPENCV_CODECS_PLUGIN;
  std::string tried, error;
  Dl_info self{};
  std::vector<std::string> candidates;
  if (dladdr(reinterpret_cast<void*>(&load), &self) && self.dli_fname) {
    const std::string lib = self.dli_fname;
    const auto slash = lib.find_last_of('/');
    if (slash != std::string::npos) candidates.push_back(lib.substr(0, slash + 1) + name);
  }
  candidates.push_back(name);
  for (const std::string& c : candidates) {
    void* handle = dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* e = dlerror();
      error += std::string(error.empty() ? "" : "; ") + (e ? e : c + ": not loadable");
      continue;
    }
    using Entry = const Api* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, kEntryPoint));
    if (entry) return entry();
    error += std::string(error.empty() ? "" : "; ") + c + ": no symbol " + kEntryPoint;
    dlclose(handle);
  }
  throw std::runtime_error("cannot load OpenCV's image codecs (" + name +
                           ", needed for every format but plain TIFF): " + error);
}

}  // namespace

const Api& api() {
  static const Api* const loaded = load();  // a throw leaves it unset: the next call retries
  return *loaded;
}

}  // namespace opencv_codecs
}  // namespace erfinv_stage
