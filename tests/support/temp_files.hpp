#pragma once
// Scratch files for tests: one directory per tag and process (ctest runs test cases
// concurrently), all removed when the process exits normally (a crashed test keeps its files
// for inspection; set HPMSEIS_KEEP_SCRATCH=1 to keep them always).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <string>

namespace hpmseis::testing {

/// The scratch directories this process created; their destructor removes them at exit.
class ScratchRegistry {
 public:
  ~ScratchRegistry() {
    const char* keep = std::getenv("HPMSEIS_KEEP_SCRATCH");
    if (keep && *keep && std::string(keep) != "0") return;
    for (const auto& d : dirs_) {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  }
  /// True the first time `dir` is registered.
  bool add(const std::filesystem::path& dir) {
    std::lock_guard<std::mutex> lock(mutex_);
    return dirs_.insert(dir).second;
  }
  static ScratchRegistry& instance() {
    static ScratchRegistry registry;
    return registry;
  }

 private:
  std::mutex mutex_;
  std::set<std::filesystem::path> dirs_;
};

/// $TMPDIR/hpmseis_<tag>_<pid>, created empty on first use, removed at exit.
inline std::filesystem::path scratch_dir(const std::string& tag) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("hpmseis_" + tag + "_" + std::to_string(::getpid()));
  if (ScratchRegistry::instance().add(p)) std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

/// Writes `text` to scratch_dir(tag)/name and returns the path.
inline std::string write_temp_file(const std::string& tag, const std::string& name,
                                   const std::string& text) {
  const std::filesystem::path p = scratch_dir(tag) / name;
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace hpmseis::testing
