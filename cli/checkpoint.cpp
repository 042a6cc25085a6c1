#include "cli/checkpoint.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace hpmseis::app {
namespace {

constexpr const char* kFormat = "hpmseis checkpoint 1";

// Written by whichever thread receives the signal: a lock-free atomic (async-signal-safe).
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int sig) {
  int none = 0;
  g_stop_signal.compare_exchange_strong(none, sig);  // the first signal names the stop
  // A second SIGINT or SIGTERM ends the process at once (the default action).
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace

void write_identity(StateWriter& w, const RunIdentity& id) {
  w.text("format", kFormat);
  w.text("hpmseis_version", HPMSEIS_VERSION);
  w.text("method", id.method);
  w.text("scene", id.scene);
  w.text("scene_absolute", id.scene_absolute);
  w.value("n_sets", static_cast<std::uint64_t>(id.sets.size()));
  for (const std::string& s : id.sets) w.text("set", s);
  w.text("scene_text", id.scene_text);
  w.value("sources", id.sources);
}

RunIdentity read_identity(StateReader& r) {
  std::string format, version;
  r.text("format", format);
  if (format != kFormat) r.mismatch("it is '" + format + "', not a '" + kFormat + "' file");
  r.text("hpmseis_version", version);
  if (version != HPMSEIS_VERSION)
    r.mismatch("it was written by hpmseis " + version + ", this is " HPMSEIS_VERSION);
  RunIdentity id;
  r.text("method", id.method);
  r.text("scene", id.scene);
  r.text("scene_absolute", id.scene_absolute);
  std::uint64_t n = 0;
  r.value("n_sets", n);
  if (n > 10000) r.mismatch("damaged --set list");
  id.sets.resize(static_cast<std::size_t>(n));
  for (std::string& s : id.sets) r.text("set", s);
  r.text("scene_text", id.scene_text);
  r.value("sources", id.sources);
  return id;
}

std::string checkpoint_directory(const std::string& dir) {
  return (std::filesystem::path(dir) / "checkpoint").string();
}

std::string checkpoint_path(const std::string& dir) {
  return (std::filesystem::path(dir) / "checkpoint" / "state.bin").string();
}

std::string final_state_path(const std::string& dir) {
  return (std::filesystem::path(dir) / "checkpoint" / "final.bin").string();
}

void write_checkpoint(const std::string& path, std::string payload) {
  // For tests of interrupted runs (docs/scene.md, Checkpoint): with
  // HPMSEIS_STOP_AT_CHECKPOINT=N the process suspends itself, as Ctrl-Z would, just before it
  // writes its N-th checkpoint, so that a signal sent while it is stopped lands at a known step
  // (for N >= 2, with the outputs one checkpoint interval ahead of the last checkpoint) on any
  // machine.
  static long written = 0;
  if (const char* stop = std::getenv("HPMSEIS_STOP_AT_CHECKPOINT"))
    if (std::strtol(stop, nullptr, 10) == ++written) ::raise(SIGSTOP);
  const std::uint64_t hash = fnv1a(payload.data(), payload.size());
  payload.append(reinterpret_cast<const char*>(&hash), sizeof hash);
  write_file_atomically(path, payload, true);
}

std::string read_checkpoint(const std::string& dir) {
  const std::string path = checkpoint_path(dir);
  if (!std::filesystem::is_directory(dir))
    throw InputError("--resume " + dir + ": no such directory; give the output directory of the "
                     "run to continue");
  if (!std::filesystem::exists(path))
    throw InputError("--resume " + dir + ": there is no checkpoint (" + path +
                     "): the run completed (see summary.json), or it stopped before writing one "
                     "(checkpoints: [checkpoint] every_steps / every_minutes, and on SIGINT or "
                     "SIGTERM); start it again with hpmseis run SCENE");
  return read_checkpoint_file(path);
}

std::string read_checkpoint_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the checkpoint");
  std::stringstream buf;
  buf << in.rdbuf();
  std::string data = buf.str();
  std::uint64_t stored = 0;
  if (data.size() < sizeof stored)
    throw InputError(path + ": the checkpoint is truncated; it cannot be resumed");
  std::memcpy(&stored, data.data() + data.size() - sizeof stored, sizeof stored);
  data.resize(data.size() - sizeof stored);
  if (fnv1a(data.data(), data.size()) != stored)
    throw InputError(path + ": the checkpoint is damaged (its hash does not match); it cannot be "
                     "resumed");
  return data;
}

void install_stop_handlers() {
  g_stop_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // writes and waits in progress carry on
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int stop_signal() { return g_stop_signal.load(); }

namespace {

/// The process named in a lock file (its pid line), or "another process".
std::string lock_owner(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string owner = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  while (!owner.empty() && (owner.back() == '\n' || owner.back() == ' ')) owner.pop_back();
  return owner.empty() ? std::string("another process") : "process " + owner;
}

}  // namespace

std::optional<std::string> output_directory_owner(const std::string& dir) {
  const std::string path = checkpoint_directory(dir) + "/lock";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;  // no lock file: no run has the directory
  std::optional<std::string> owner;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) owner = lock_owner(fd);
  ::close(fd);  // releases the shared lock taken for the test
  return owner;
}

std::optional<std::string> lock_output_directory(const std::string& dir, int& fd) {
  const std::string path = checkpoint_directory(dir) + "/lock";
  fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return std::nullopt;  // cannot lock (read-only?): the writes will say more
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) == 0) (void)!::write(fd, pid.data(), pid.size());
    return std::nullopt;
  }
  const std::string owner = lock_owner(fd);
  ::close(fd);
  fd = -1;
  return owner;
}

}  // namespace hpmseis::app
