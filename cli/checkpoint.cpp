#include "cli/checkpoint.hpp"

#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace hpmseis::app {
namespace {

constexpr const char* kFormat = "hpmseis checkpoint 1";

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
  std::signal(sig, SIG_DFL);  // a second Ctrl-C ends the process at once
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
  return id;
}

std::string checkpoint_directory(const std::string& dir) {
  return (std::filesystem::path(dir) / "checkpoint").string();
}

std::string checkpoint_path(const std::string& dir) {
  return (std::filesystem::path(dir) / "checkpoint" / "state.bin").string();
}

void write_checkpoint(const std::string& dir, std::string payload) {
  const std::uint64_t hash = fnv1a(payload.data(), payload.size());
  payload.append(reinterpret_cast<const char*>(&hash), sizeof hash);
  write_file_atomically(checkpoint_path(dir), payload);
}

std::string read_checkpoint(const std::string& dir) {
  const std::string path = checkpoint_path(dir);
  if (!std::filesystem::is_directory(dir))
    throw InputError("--resume " + dir + ": no such directory; give the output directory of the "
                     "run to continue");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError("--resume " + dir + ": there is no checkpoint (" + path +
                     "): the run completed (see summary.json), or it stopped before writing one "
                     "(checkpoints: [checkpoint] every_steps / every_minutes, and on SIGINT or "
                     "SIGTERM); start it again with hpmseis run SCENE");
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
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

int stop_signal() { return g_stop_signal; }

}  // namespace hpmseis::app
