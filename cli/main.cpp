// hpmseis: command-line entry point. Parses arguments and hands over to the commands.
// Exit status: 0 success, 2 bad input (one message on stderr), 3 run failure (e.g. blow-up;
// outputs so far stay valid), 4 internal error, 128 + signal number for a run stopped by SIGINT
// (130) or SIGTERM (143) after writing a checkpoint.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/profile_command.hpp"
#include "cli/scene_keys.hpp"
#include "core/error.hpp"

namespace {

/// OpenMP threads that wait for work sleep instead of spinning: libgomp's default spins, which
/// makes a run 10-20x slower when another process shares the cores. libgomp reads
/// OMP_WAIT_POLICY once, when it is loaded (before main), so `run` and `particlize` (the
/// commands with OpenMP loops) start the program again with OMP_WAIT_POLICY=passive: exec keeps
/// the process id, argv, the other variables and the open files, and so the exit status and
/// signals seen by the caller. The new process finds the variable set and goes on, so this
/// happens once. A user's OMP_WAIT_POLICY (or GOMP_SPINCOUNT, libgomp's own spin setting) is
/// kept as given.
void default_to_passive_waiting(int argc, char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  const std::string command = argc > 1 ? argv[1] : "";
  if (command != "run" && command != "particlize") return;  // no OpenMP work: no restart
  if (::setenv("OMP_WAIT_POLICY", "passive", 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  // exec failed (no /proc?): go on with libgomp's default; the results do not depend on it.
}

/// Edit distance with transpositions ("rnu" is one from "run"), for "did you mean" hints.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1,
                          d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

/// A word where a command (or a kind of plot) must come that is none of them: CLI11 would only
/// say that a subcommand is required. Returns the message, naming the closest one.
std::optional<std::string> unknown_command(CLI::App& app, int argc, char** argv) {
  CLI::App* level = &app;
  std::string path = "hpmseis";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    const auto subs = level->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty() || word.empty() || word[0] == '-') return std::nullopt;
    CLI::App* next = nullptr;
    std::string names, best;
    std::size_t best_distance = 3;  // suggest only names at most 2 edits away
    for (CLI::App* sub : subs) {
      const std::string name = sub->get_name();
      if (name == word) next = sub;
      names += (names.empty() ? "" : ", ") + name;
      const std::size_t dist = edit_distance(word, name);
      if (dist < best_distance && dist < name.size()) best_distance = dist, best = name;
    }
    if (!next)
      return "'" + word + "' is not " + (level == &app ? "a hpmseis command" : "a kind of " + path) +
             (best.empty() ? "" : "; did you mean '" + best + "'?") + " (" +
             (level == &app ? "commands" : "kinds") + ": " + names + "; " + path + " --help)";
    level = next;
    path += " " + word;
  }
  return std::nullopt;
}

void add_common(CLI::App* cmd, hpmseis::app::CommonOptions& o, bool scene_required = true) {
  auto* scene = cmd->add_option("scene", o.scene, "scene file (TOML, see docs/scene.md)");
  if (scene_required) scene->required();
  cmd->add_option("--out", o.out, "output directory (default: output.directory of the scene, "
                                  "else out/<scene stem>)");
  cmd->add_option("--set", o.sets, "override a scene key, e.g. --set particles.spacing=0.5 "
                                   "(repeatable)")
      ->allow_extra_args(false);
  cmd->add_flag("--quiet,-q", o.quiet, "print nothing on stdout (run.log is still written)");
}

}  // namespace

int main(int argc, char** argv) {
  default_to_passive_waiting(argc, argv);
  CLI::App app{"hpmseis " HPMSEIS_VERSION
               ": 2D P-SV seismic wave simulation with the Hamiltonian particle method"};
  app.set_version_flag("--version", "hpmseis " HPMSEIS_VERSION);
  app.require_subcommand(1);

  hpmseis::app::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand("run", "simulate a scene");
  add_common(run_cmd, run, false);  // not with --resume
  run_cmd->add_option("--method", run.method, "hpm (default), fdm (staggered-grid finite differences, box domains) or fem (Q4 finite elements on a gmsh mesh)");
  run_cmd->add_option("--threads", run.threads, "OpenMP threads (default: all cores)");
  run_cmd->add_option("--resume", run.resume,
                      "continue the run in DIR from its checkpoint (DIR/checkpoint/state.bin), "
                      "bitwise as if it had not stopped; no SCENE then. With --set "
                      "time.duration=T: continue a completed or stopped run to t = T");
  run_cmd->add_flag("--overwrite", run.overwrite,
                    "replace the earlier run in the output directory (a run directory is "
                    "refused otherwise; never one a run is writing)");
  run_cmd->add_flag("--dry-run", run.dry_run,
                    "set up the run and print the banner, memory, disk and a time estimate "
                    "(from a probe of a few steps); write nothing");
  run_cmd->footer(
      "Examples:\n"
      "  hpmseis run samples/fullspace_small.toml\n"
      "  hpmseis run scene.toml --out out/fine --set particles.spacing=0.5 --set time.duration=0.2\n"
      "  hpmseis run scene.toml --method fdm --out out/fdm\n"
      "  hpmseis run scene.toml --dry-run                 # banner, memory, disk, time; no run\n"
      "  hpmseis run scene.toml --out DIR --overwrite     # replace the earlier run in DIR\n"
      "  hpmseis run --resume DIR                         # continue a stopped run\n"
      "  hpmseis run --resume DIR --set time.duration=0.4 # continue a run to t = 0.4 s\n"
      "Output directory: --out, else output.directory, else out/<scene stem>. A directory that\n"
      "holds a run (a checkpoint, summary.json, run.log or a run's outputs) is refused unless\n"
      "--overwrite.\n"
      "Exit status: 0 done; 2 bad input (nothing written); 3 the run failed (blow-up); 4 internal\n"
      "error; 130 / 143 stopped by SIGINT / SIGTERM after writing a checkpoint.\n"
      "Scene keys: docs/scene.md; man hpmseis.");

  hpmseis::app::CommonOptions particlize;
  CLI::App* part_cmd =
      app.add_subcommand("particlize", "fill the domain with particles and write particles.vtu");
  add_common(part_cmd, particlize);
  part_cmd->footer(
      "Writes DIR/particles.vtp (ParaView), DIR/particles.vtu (meshio), DIR/particlize.log and\n"
      "DIR/particlize.json; a run's files in the same directory are left alone.\n"
      "Examples:\n"
      "  hpmseis particlize samples/gmsh/two_layers.toml --out out/layers\n"
      "  hpmseis particlize scene.toml --set particles.surface=fitted");

  hpmseis::app::ExactOptions exact;
  CLI::App* exact_cmd = app.add_subcommand(
      "exact", "exact full-space or half-space (Lamb) seismograms at the scene's receivers "
               "(homogeneous media)");
  add_common(exact_cmd, exact);
  exact_cmd->add_option("--sample-interval", exact.sample_interval,
                        "sample interval in s (default 1/(100 f0))");
  exact_cmd->add_flag("--half-space", exact.half_space,
                      "Lamb's problem: the box's top (y = ymax) is a free surface, the medium "
                      "extends below it without bound; receivers must lie on the surface");
  exact_cmd->footer(
      "Writes DIR/exact/NAME.csv per receiver (the same columns as a run's seismograms).\n"
      "Examples:\n"
      "  hpmseis exact samples/fullspace_small.toml --out out/fullspace_small\n"
      "  hpmseis exact lamb.toml --half-space --sample-interval 1e-4");

  hpmseis::app::CompareOptions compare;
  CLI::App* cmp_cmd = app.add_subcommand(
      "compare", "misfit of seismogram A against reference B (CSV files of any method)");
  cmp_cmd->add_option("trace", compare.trace, "seismogram CSV to judge")->required();
  cmp_cmd->add_option("reference", compare.reference, "reference seismogram CSV")->required();
  cmp_cmd->add_option("--window", compare.window, "time window t1,t2 in s (default: common span)");
  cmp_cmd->add_option("--components", compare.components, "comma-separated, of vx,vy,ux,uy");
  cmp_cmd->add_option("--max-shift", compare.max_shift, "largest time shift searched (s)");
  cmp_cmd->add_flag("--json", compare.json, "print JSON");
  cmp_cmd->add_flag("--force", compare.force,
                    "compare even when the headers name different receivers or sources, or the "
                    "times overlap over less than half of the shorter trace");
  cmp_cmd->footer(
      "Examples:\n"
      "  hpmseis compare out/hpm/seismograms/R1.csv out/hpm/exact/R1.csv --window 0,0.13\n"
      "  hpmseis compare out/hpm/seismograms/R1.csv out/fdm/seismograms/R1.csv --components vy --json");

  CLI::App* keys_cmd = app.add_subcommand(
      "keys", "list every scene key: its table, type, unit, default and meaning (docs/scene.md)");
  keys_cmd->footer(
      "Examples:\n"
      "  hpmseis keys\n"
      "  hpmseis keys | grep '^hpm\\.'");

  hpmseis::app::ProfileOptions profile;
  CLI::App* prof_cmd = app.add_subcommand(
      "profile", "terrain cross-section of a DEM raster (GDAL) as a distance,elevation CSV");
  prof_cmd->add_option("raster", profile.raster, "DEM raster (GeoTIFF or any format GDAL reads)")
      ->required();
  prof_cmd->add_option("--from", profile.from, "start point x,y in the raster's CRS (lon,lat for "
                                               "geographic rasters)")
      ->required();
  prof_cmd->add_option("--to", profile.to, "end point x,y")->required();
  prof_cmd->add_option("--step", profile.step, "sample spacing along the line (m)")->required();
  prof_cmd->add_option("--out", profile.out, "output CSV file")->required();
  prof_cmd->add_flag("--quiet,-q", profile.quiet, "print nothing on stdout");
  prof_cmd->footer(
      "Example:\n"
      "  hpmseis profile dem.tif --from 500000,4100000 --to 502000,4100000 --step 10 --out terrain.csv\n"
      "The CSV (distance,elevation in m) is a scene's domain.file for domain.type = \"profile\".");

  hpmseis::app::PlotOptions plot;
  CLI::App* plot_cmd = app.add_subcommand(
      "plot", "PNG figures: particle-motion hodograms, waveform overlays, record sections, "
              "snapshot images (renders headless through a private Xvfb when there is no display)");
  plot_cmd->require_subcommand(1);
  auto plot_kind = [&](const char* kind, const char* help, const char* inputs) {
    CLI::App* c = plot_cmd->add_subcommand(kind, help);
    c->add_option("inputs", plot.inputs, inputs)->required();
    c->add_option("--output,-o", plot.output, "PNG file to write")->required();
    c->add_option("--title", plot.title, "figure title");
    c->add_option("--size", plot.size, "WIDTHxHEIGHT in pixels (default: 1200x800 for overlays, by panel count or domain shape otherwise)");
    c->callback([&plot, kind] { plot.kind = kind; });
    return c;
  };
  CLI::App* hodo = plot_kind("hodogram", "particle motion at receivers, coloured by time, with the sense of rotation",
                             "run directories or seismogram CSV files");
  hodo->add_option("--receivers", plot.receivers, "receiver names (default: all)")->delimiter(',');
  hodo->add_option("--quantity", plot.quantity, "displacement (default) or velocity");
  hodo->add_option("--window", plot.window, "time window t1,t2 in s (default: the whole trace)");
  CLI::App* over = plot_kind("overlay", "two or more seismograms on one axis (the first is the "
                                        "reference, dotted) with misfits and differences",
                             "seismogram CSV files, the reference first");
  over->add_option("--labels", plot.labels, "legend labels, in input order")->delimiter(',');
  over->add_option("--component", plot.component, "vx, vy (default), ux or uy");
  over->add_option("--window", plot.window, "time window t1,t2 in s (default: common span)");
  CLI::App* sect = plot_kind("section", "traces along a receiver line at their offsets",
                             "run directories or seismogram CSV files");
  sect->add_option("--receivers", plot.receivers, "receiver names (default: all)")->delimiter(',');
  sect->add_option("--component", plot.component, "vx, vy (default), ux or uy");
  sect->add_option("--window", plot.window, "time window t1,t2 in s");
  sect->add_option("--along", plot.along, "offset axis: x (default) or y");
  sect->add_option("--overlap", plot.overlap, "largest peak in receiver spacings (default 0.8)");
  sect->add_option("--normalize", plot.normalize, "section (default: one scale for all traces) or trace (each to its own peak)");
  sect->add_option("--speeds", plot.speeds, "arrival lines |receiver - source| / v + t0 (the source's own position, depth included), e.g. 4000,2310,2124");
  sect->add_option("--t0", plot.t0, "time shift of the arrival lines (s), e.g. the wavelet peak");
  CLI::App* snap = plot_kind("snapshot", "image of a snapshot field (symmetric colour scale; sequential for a magnitude) and the domain outline",
                             "a .vtu snapshot, or a .pvd series with --time");
  snap->add_option("--field", plot.field, "point array (default velocity_m_per_s)");
  snap->add_option("--component", plot.field_component, "of a vector array: x, y (default) or magnitude (sequential colour scale); none for a scalar array");
  snap->add_option("--range", plot.range, "colour scale +-RANGE (default: 99.5th percentile of |value|)");
  snap->add_option("--time", plot.time, "for a .pvd: the snapshot nearest this time (s); a time outside the series is an error");
  snap->add_option("--spacing", plot.spacing, "pixel size in m (default: the run's spacing)");
  hodo->footer("Example:\n  hpmseis plot hodogram out/paper_fig7 --receivers behind_hill "
               "--window 0.25,0.35 -o motion.png");
  over->footer("Example:\n  hpmseis plot overlay out/fdm/seismograms/R1.csv "
               "out/hpm/seismograms/R1.csv --labels FDM,HPM -o vy.png");
  sect->footer("Example:\n  hpmseis plot section out/run --speeds 4000,2310 -o section.png");
  snap->footer("Example:\n  hpmseis plot snapshot out/run/snapshots/particles.pvd --time 0.1 "
               "-o vy_100ms.png");
  plot_cmd->footer("Kinds: hodogram, overlay, section, snapshot; hpmseis plot KIND --help for each.");
  app.footer("hpmseis COMMAND --help shows a command's options and examples; man hpmseis; the "
             "scene keys: docs/scene.md.");

  if (const auto unknown = unknown_command(app, argc, argv)) {
    std::fprintf(stderr, "hpmseis: error: %s\n", unknown->c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    run.method_given = run_cmd->count("--method") > 0;
    if (*run_cmd) return hpmseis::app::run_command(run);
    if (*part_cmd) return hpmseis::app::particlize_command(particlize);
    if (*exact_cmd) return hpmseis::app::exact_command(exact);
    if (*cmp_cmd) return hpmseis::app::compare_command(compare);
    if (*keys_cmd) {
      std::fputs(hpmseis::app::scene_key_listing().c_str(), stdout);
      return 0;
    }
    if (*prof_cmd) return hpmseis::app::profile_command(profile);
    if (*plot_cmd) return hpmseis::app::plot_command(plot);
  } catch (const hpmseis::InputError& e) {
    std::fprintf(stderr, "hpmseis: error: %s\n", e.what());
    return 2;
  } catch (const hpmseis::RuntimeFailure& e) {
    std::fprintf(stderr, "hpmseis: error: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hpmseis: internal error: %s\n", e.what());
    return 4;
  }
  return 0;
}
