#include "cli/output_paths.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace hpmseis::app {
namespace {

/// Why `dir` (an existing directory) cannot take new files, or empty if it can. access() also
/// reports a read-only file system (EROFS), for root too.
std::string unwritable_reason(const std::filesystem::path& dir) {
  if (::access(dir.c_str(), W_OK | X_OK) == 0) return {};
  return errno == EROFS ? "it is on a read-only file system" : "it is not writable (" +
                                                                   std::string(std::strerror(errno)) + ")";
}

}  // namespace

void check_output_directory(const std::string& dir, const std::string& option) {
  namespace fs = std::filesystem;
  const std::string what = option + " " + dir;
  std::error_code ec;
  const fs::path p = fs::absolute(dir.empty() ? fs::path(".") : fs::path(dir), ec);
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec))
      throw InputError(what + ": a file of that name exists, so it cannot be the output "
                       "directory; give the path of a directory (new or existing)");
    const std::string why = unwritable_reason(p);
    if (!why.empty())
      throw InputError(what + ": the output directory cannot be written: " + why +
                       "; choose another " + option);
    return;
  }
  // The nearest existing parent must be a directory in which the missing ones can be made.
  fs::path parent = p.parent_path();
  while (!parent.empty() && !fs::exists(parent, ec) && parent != parent.parent_path())
    parent = parent.parent_path();
  if (!fs::is_directory(parent, ec))
    throw InputError(what + ": cannot create the output directory: '" + parent.string() +
                     "' is a file; choose another " + option);
  const std::string why = unwritable_reason(parent);
  if (!why.empty())
    throw InputError(what + ": cannot create the output directory in '" + parent.string() +
                     "': " + why + "; choose another " + option);
}

void check_output_file(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  const std::string what = option + " " + path;
  std::error_code ec;
  const fs::path p = fs::absolute(path, ec);
  if (fs::is_directory(p, ec))
    throw InputError(what + ": is a directory; give a file name, e.g. " + option + " " +
                     (fs::path(path) / "out").string());
  const fs::path parent = p.parent_path();
  if (!fs::exists(parent, ec))
    throw InputError(what + ": the directory '" + fs::path(path).parent_path().string() +
                     "' does not exist; create it first (mkdir -p) or give another path");
  if (!fs::is_directory(parent, ec))
    throw InputError(what + ": '" + fs::path(path).parent_path().string() +
                     "' is a file, not a directory; give another path");
  const std::string why = unwritable_reason(parent);
  if (!why.empty())
    throw InputError(what + ": cannot write into '" + parent.string() + "': " + why +
                     "; give another path");
  if (fs::exists(p, ec) && ::access(p.c_str(), W_OK) != 0)
    throw InputError(what + ": the file exists and cannot be overwritten (" +
                     std::string(std::strerror(errno)) + "); give another path");
}

void create_output_directory(const std::string& dir, const std::string& option) {
  check_output_directory(dir, option);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(option + " " + dir + ": cannot create the output directory: " +
                     (ec ? ec.message() : std::string("a file of that name exists")) +
                     "; choose another " + option);
}

}  // namespace hpmseis::app
