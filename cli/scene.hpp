#pragma once
// The scene file (TOML, docs/scene.md) parsed strictly: unknown keys, wrong types, missing
// required keys and unphysical values are InputErrors that name the file and line (or the
// --set override) and the dotted key, e.g. "scene.toml:12:1: material.0.vs: ...".
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geometry/domain.hpp"
#include "geometry/profile.hpp"
#include "particlizer/lattice_fill.hpp"
#include "postproc/initial_wave.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "solver/common/material.hpp"
#include "solver/hpm/hpm_simulation.hpp"

namespace hpmseis::app {

/// Where a key came from, for messages: "file:line:col" or "--set key=value".
struct KeyOrigin {
  std::string text;
};

struct Scene {
  std::string path;   ///< scene file as given
  std::string title;

  std::string domain_type;              ///< "box", "profile" or "gmsh"
  geometry::BoxSpec box;                ///< type = "box"
  geometry::ProfileDomainSpec profile;  ///< type = "profile" (file resolved against the scene)
  std::string gmsh_file;                ///< type = "gmsh" (resolved against the scene)
  std::vector<geometry::InterfaceSpec> interfaces;  ///< [[interface]] layers
  /// [boundary] absorbing as given (box sides, or profile sides); absent: the type's default.
  std::optional<std::vector<std::string>> absorbing;
  std::vector<solver::Material> materials;
  double spacing = 0.0;  ///< [particles] spacing h (m)
  particles::SurfaceMode surface = particles::SurfaceMode::staircase;  ///< [particles] surface
  solver::HpmParameters hpm;
  int fdm_order = 4;              ///< [fdm] order: 2 or 4
  bool fdm_cpml = false;          ///< [fdm] absorber = "cpml" (default "sponge")
  bool hpm_cpml = false;          ///< [hpm] absorber = "cpml" (experimental; default "sponge")
  /// [hpm] free_surface: "auto" (consistent where it applies), "consistent" or "natural".
  std::string hpm_free_surface = "auto";
  /// [hpm] stabiliser as given ("auto", "dispersion_free" or "kondo") and, for "auto", why
  /// it chose what it chose (the banner's line).
  std::string hpm_stabiliser_given = "auto";
  std::string hpm_stabiliser_reason;
  /// [time] scheme: true for "auto" (the default). HPM then steps with the fourth-order scheme
  /// with the dispersion-free stabiliser, unless the C-PML or output.remove_time_dispersion
  /// (both made for Verlet) is asked; with Kondo's stabiliser, and for FDM and FEM, Verlet.
  /// time.scheme holds HPM's choice, time_scheme_reason says why.
  bool time_scheme_auto = true;
  std::string time_scheme_reason;
  double fdm_spacing = 0.0;       ///< [fdm] spacing (m); default particles.spacing
  double fem_element_size = 0.0;  ///< [fem] element_size (m); default particles.spacing
  solver::TimeSettings time;  ///< duration, dt, safety (steps intervals filled by the app)

  std::vector<solver::PointSource> sources;
  /// [initial_wave]: an analytic wavefield at t = 0 (HPM), with or without sources.
  std::optional<postproc::InitialWave> initial_wave;
  std::vector<solver::Receiver> receivers;
  /// Per source / receiver: `on_surface = true` puts it on the free surface above its x.
  std::vector<char> source_on_surface, receiver_on_surface;
  /// Per receiver: the scene key of its position, for messages ("receiver.2.position", or
  /// "receiver_line.0.from" for the receivers of a [[receiver_line]]).
  std::vector<std::string> receiver_keys;

  std::optional<double> absorbing_width;  ///< [boundary] width (m)
  std::optional<double> absorbing_wavelengths;  ///< [boundary] width_wavelengths (vp_max / f0)

  std::string output_directory;   ///< output.directory, or out/<scene stem>
  double snapshot_interval = 0.0; ///< s; 0 = none
  /// output.snapshot_fields: what each snapshot carries.
  struct SnapshotFields {
    bool velocity = true, displacement = true, divergence = false, curl = false;
  } snapshot_fields;
  /// output.seismogram_formats besides the contract's CSV: Seismic Unix and SAC binary.
  bool write_su = false, write_sac = false;
  std::optional<double> sample_interval;  ///< s; default every time step
  std::optional<double> energy_interval;  ///< s; default every 10 time steps
  /// output.remove_time_dispersion: also write seismograms/NAME.tdc.csv with Verlet's time
  /// dispersion removed (postproc/time_dispersion) when the run completes.
  bool remove_time_dispersion = false;
  /// [checkpoint]: a checkpoint (DIR/checkpoint/state.bin, for run --resume) every this many
  /// steps (0 = not by steps) and every this many minutes of wall time (0 = not by time).
  std::size_t checkpoint_every_steps = 0;
  double checkpoint_every_minutes = 10.0;
  /// [checkpoint] keep_final: a completed run keeps its last state (DIR/checkpoint/final.bin)
  /// so that it can be continued to a longer duration.
  bool checkpoint_keep_final = true;

  /// Plausibility warnings ("file:line:col: key: text"; a Ricker whose t0 cuts it off, a
  /// wavelet file longer than the run): the run prints them in its banner.
  std::vector<std::string> warnings;

  /// Origin of each dotted key ("source.0.f0"), for later error messages.
  std::map<std::string, KeyOrigin> origins;
  /// "file:line" (or --set) of a dotted key; the scene path if unknown.
  std::string where(const std::string& key) const;
};

/// Reads and validates a scene; `overrides` are "dotted.key=value" strings from --set.
/// `read_from` (resuming a run): the TOML is read from that file (the copy the run kept) while
/// `path` still gives the scene's name, title and the directory its relative file paths are in.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides,
                 const std::string& read_from = {});

}  // namespace hpmseis::app
