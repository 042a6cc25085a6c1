#pragma once
// Checkpoints of `hpmseis run`: DIR/checkpoint/state.bin holds what a resumed run
// needs (the scene text, the --set overrides, the method, the solver's and the outputs'
// state), written atomically (temp file, then rename) with a trailing FNV-1a hash, so a kill at
// any moment leaves either the previous checkpoint or the new one, never a torn file.
// SIGINT / SIGTERM ask the time loop to stop: it writes a checkpoint and closes every output.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/state_io.hpp"

namespace hpmseis::app {

/// What identifies a run: enough to set it up again from the checkpoint alone.
struct RunIdentity {
  std::string method;          ///< hpm, fdm or fem
  std::string scene;           ///< the scene path as given (shown in the outputs)
  std::string scene_absolute;  ///< its absolute path (relative files are resolved from there)
  std::vector<std::string> sets;  ///< --set overrides
  std::string scene_text;      ///< the scene file's content when the run started
  /// Fingerprint of what the scene read besides its text that the solver's own fingerprints
  /// do not see: the sources (positions, amplitudes, wavelets, sampled wavelet files).
  std::uint64_t sources = 0;
};

void write_identity(StateWriter& w, const RunIdentity& id);
/// Reads the header records; throws InputError (naming `source`) for another format or version.
RunIdentity read_identity(StateReader& r);

/// DIR/checkpoint and DIR/checkpoint/state.bin (a run that stopped before its end).
std::string checkpoint_directory(const std::string& dir);
std::string checkpoint_path(const std::string& dir);
/// DIR/checkpoint/final.bin: the state of a completed run at its last step, for continuing it
/// to a longer duration (`run --resume DIR --set time.duration=T`); same format.
std::string final_state_path(const std::string& dir);
/// Appends the hash to `payload` and writes it atomically (and durably) to `path`.
void write_checkpoint(const std::string& path, std::string payload);
/// The payload of the checkpoint of DIR; InputError if it is missing, truncated or damaged.
std::string read_checkpoint(const std::string& dir);
/// The payload of the checkpoint file `path` (which exists); InputError if it is damaged.
std::string read_checkpoint_file(const std::string& path);

/// SIGINT and SIGTERM set a flag (a second signal kills at once, the default action).
void install_stop_handlers();
/// The signal that asked for a stop (the first one), or 0.
int stop_signal();

/// Takes an exclusive lock on DIR/checkpoint/lock for the life of the process (fd stays open),
/// so two runs (say, a resume while the original still runs) never write one directory.
/// Returns who holds it when it is taken already.
std::optional<std::string> lock_output_directory(const std::string& dir, int& fd);
/// Who holds the lock of DIR now (as lock_output_directory would say), without creating or
/// changing anything in DIR; empty when nobody does.
std::optional<std::string> output_directory_owner(const std::string& dir);

}  // namespace hpmseis::app
