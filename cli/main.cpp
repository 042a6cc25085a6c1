// hpmseis: command-line entry point. Parses arguments and hands over to the commands.
// Exit status: 0 success, 2 bad input (one message on stderr), 3 run failure (e.g. blow-up;
// outputs so far stay valid), 4 internal error, 128 + signal number for a run stopped by SIGINT
// (130) or SIGTERM (143) after writing a checkpoint.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "cli/commands.hpp"
#include "cli/profile_command.hpp"
#include "cli/scene_keys.hpp"
#include "core/error.hpp"

namespace {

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
                      "bitwise as if it had not stopped; no SCENE then");

  hpmseis::app::CommonOptions particlize;
  CLI::App* part_cmd =
      app.add_subcommand("particlize", "fill the domain with particles and write particles.vtu");
  add_common(part_cmd, particlize);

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

  CLI::App* keys_cmd = app.add_subcommand(
      "keys", "list every scene key: its table, type, unit, default and meaning (docs/scene.md)");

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
