// Where a capture may write its images: inside one configured root, never elsewhere. A goal's
// save_dir comes off the network, so "../../etc", "/home/someone" or a symlink inside the root
// that points out of it must be refused before anything is created.
#pragma once

#include <filesystem>
#include <string>

namespace erfinv_stage {

// The folder for `requested` under `root`: a relative path is taken below the root, an absolute
// one must already lie within it. Refused (InvalidArgument naming save_dir, the value and the
// root): an empty root, a ".." component, and a path whose existing part resolves (symlinks
// followed) outside the root. Creates nothing. The root itself need not exist yet.
std::filesystem::path confine_save_dir(const std::string& root, const std::string& requested);

}  // namespace erfinv_stage
