#pragma once
// Fuzz entries, one per reader of user files, independent of the fuzzing engine: libFuzzer
// (libfuzzer_main.cpp, clang) and the corpus replay (replay.cpp, any compiler) call the same
// functions. Each writes the bytes to a file in a private temporary folder and runs the real
// reader on it. Bad input must end in an InputError; anything else (another exception, a
// crash, a sanitizer report, a hang) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

namespace hpmseis::fuzz {

/// What an input did: accepted, or refused with an InputError (whose message is kept).
struct Outcome {
  bool accepted = false;
  std::string message;  ///< the InputError's text when refused
};

/// The bytes as a scene file (load_scene). Lines "#set KEY=VALUE" (TOML comments) are also
/// passed as --set overrides. Next to the scene lie files it may name: terrain.csv,
/// wavelet.csv, model.txt (a material grid) and model.geo.
Outcome scene(const std::uint8_t* data, std::size_t size);

/// The bytes as a topography profile (read_profile), then, if they read, the profile domain
/// under it (make_profile_domain, linear and spline) with a bottom below the terrain.
Outcome profile(const std::uint8_t* data, std::size_t size);

/// The bytes as a gmsh model through read_gmsh_domain: a .msh file if "$MeshFormat" appears
/// in the first 64 bytes, a .geo script otherwise. Materials "rock" and "sediment".
Outcome gmsh(const std::uint8_t* data, std::size_t size);

/// The entry of a target name ("scene", "profile", "gmsh"), or nullptr.
using Entry = Outcome (*)(const std::uint8_t*, std::size_t);
Entry entry(const std::string& target);

}  // namespace hpmseis::fuzz
