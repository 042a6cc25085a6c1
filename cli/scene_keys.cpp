#include "cli/scene_keys.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "core/format.hpp"

namespace hpmseis::app {
namespace {

// Arrays of tables: their keys are listed and overridden with an index (source.0.f0).
const char* const kArrayTables[] = {"interface", "material", "source", "receiver",
                                    "receiver_line"};

bool is_array_table(const std::string& table) {
  for (const char* t : kArrayTables)
    if (table == t) return true;
  return false;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

const SceneKey& entry(const std::string& table, const std::string& key) {
  const SceneKey* k = find_scene_key(table, key);
  if (!k) throw std::logic_error("scene key '" + table + "." + key + "' is not in the key table");
  return *k;
}

}  // namespace

const std::vector<SceneKey>& scene_keys() {
  // Keep in the order and with the names of docs/scene.md (tests/cli/keys_match_docs.py
  // compares the two). Defaults the parser takes from here are plain constants.
  static const std::vector<SceneKey> keys = {
      {"", "title", "string", "", false, "file stem", "shown in the banner and summary.json"},
      {"", "domain", "table", "", true, "", "the ground model's outline"},
      {"", "interface", "tables", "", false, "", "layer interfaces (box and profile domains)"},
      {"", "material", "tables", "", true, "", "materials; the first fills unclaimed ground"},
      {"", "particles", "table", "", true, "", "the particle lattice"},
      {"", "hpm", "table", "", false, "", "HPM parameters"},
      {"", "fdm", "table", "", false, "", "the FDM reference (--method fdm)"},
      {"", "fem", "table", "", false, "", "the FEM reference (--method fem)"},
      {"", "time", "table", "", true, "", "duration and time step"},
      {"", "initial_wave", "table", "", false, "", "an analytic wavefield at t = 0 (HPM)"},
      {"", "source", "tables", "", true, "", "sources (none with an [initial_wave])"},
      {"", "receiver", "tables", "", false, "", "receivers (seismograms/NAME.csv)"},
      {"", "receiver_line", "tables", "", false, "", "lines of receivers, named NAME01, NAME02, ..."},
      {"", "boundary", "table", "", false, "", "absorbing sides and the sponge"},
      {"", "output", "table", "", false, "", "output directory and intervals"},
      {"", "checkpoint", "table", "", false, "", "checkpoints for run --resume"},

      {"domain", "type", "string", "", true, "", "\"box\", \"profile\" or \"gmsh\""},
      {"domain", "xmin", "number", "m", true, "", "box: left side"},
      {"domain", "xmax", "number", "m", true, "", "box: right side"},
      {"domain", "ymin", "number", "m", true, "", "box: bottom"},
      {"domain", "ymax", "number", "m", true, "", "box: top"},
      {"domain", "file", "string", "", true, "",
       "profile: the topography file (distance, elevation); gmsh: the .geo or .msh model"},
      {"domain", "bottom", "number", "m", true, "", "profile: elevation of the flat bottom"},
      {"domain", "columns", "[int, int]", "", false, "[1, 2]",
       "profile: the distance and elevation columns, from 1"},
      {"domain", "distance_unit", "string", "", false, "\"m\"", "profile: \"m\" or \"km\""},
      {"domain", "resample", "number", "m", false, "none", "profile: resample at this step"},
      {"domain", "interpolation", "string", "", false, "\"linear\"",
       "profile: \"linear\" or \"spline\" between points"},

      {"interface", "file", "string", "", true, "", "a profile file spanning the domain"},
      {"interface", "material", "string", "", true, "", "the material below the interface"},
      {"interface", "columns", "[int, int]", "", false, "[1, 2]", "as for [domain]"},
      {"interface", "distance_unit", "string", "", false, "\"m\"", "as for [domain]"},

      {"material", "name", "string", "", false, "material<k>", "unique name"},
      {"material", "grid", "string", "", false, "",
       "a gridded model file of rows x y vp vs rho (instead of vp, vs, rho)"},
      {"material", "vp", "number", "m/s", true, "", "P-wave speed, 10 to 20000 m/s"},
      {"material", "vs", "number", "m/s", true, "",
       "S-wave speed, 0 (fluid) or 10 m/s up to below vp / sqrt(4/3)"},
      {"material", "rho", "number", "kg/m^3", true, "", "density, 100 to 25000 kg/m^3"},
      {"material", "artificial_force", "number", "", false, "[hpm] artificial_force",
       "HPM: E_hat / E for this material, in [0, 10]"},

      {"particles", "spacing", "number", "m", true, "", "lattice spacing h"},
      {"particles", "influence_radius", "number", "h", false, "1.9",
       "neighbour radius r_e / h, in (1, 4]"},
      {"particles", "surface", "string", "", false, "\"fitted\"",
       "\"fitted\", \"staircase\" (the paper's) or \"conforming\" free surface"},

      {"hpm", "stabiliser", "string", "", false, "\"auto\"",
       "\"auto\", \"dispersion_free\" or \"kondo\" (the paper's artificial force)"},
      {"hpm", "artificial_force", "number", "", false, "0.5", "kondo: E_hat / E, in [0, 10]; 0 = off"},
      {"hpm", "free_surface", "string", "", false, "\"auto\"",
       "\"auto\", \"consistent\" (ghosts and boundary terms) or \"natural\""},
      {"hpm", "artificial_force_factor", "number", "", false, "2",
       "d in C_i = d V_i E_hat / tr(A_i), in (0, 10]"},
      {"hpm", "nonlinear", "boolean", "", false, "false",
       "true: finite strain; false: small strain"},
      {"hpm", "weight", "string", "", false, "\"mps\"",
       "MLS weight: \"mps\", \"uniform\" or \"quadratic\""},
      {"hpm", "active_region", "boolean", "", false, "true",
       "skip particles still exactly at rest (bitwise identical)"},
      {"hpm", "active_region_margin", "number", "h", false, "none",
       "distance rule instead: skip beyond vp_max t + margin h (>= 2)"},
      {"hpm", "absorber", "string", "", false, "\"sponge\"",
       "\"sponge\" or \"cpml\" (experimental; box and profile domains)"},

      {"fdm", "order", "integer", "", false, "4", "spatial order: 2 or 4"},
      {"fdm", "spacing", "number", "m", false, "particles.spacing",
       "grid spacing; must divide the box's sides"},
      {"fdm", "absorber", "string", "", false, "\"sponge\"", "\"sponge\" or \"cpml\""},

      {"fem", "element_size", "number", "m", false, "particles.spacing",
       "target edge length of the Q4 mesh"},

      {"time", "duration", "number", "s", true, "", "simulated time"},
      {"time", "scheme", "string", "", false, "\"auto\"",
       "\"auto\", \"fourth_order\" (HPM) or \"verlet\" (the paper's; FDM, FEM)"},
      {"time", "dt", "number", "s", false, "from the stability limit",
       "time step; refused above 0.99 of the stability limit"},
      {"time", "safety", "number", "", false, "0.8",
       "default dt = safety x the stability limit; at most 0.99"},
      {"time", "allow_unstable", "boolean", "", false, "false",
       "accept a dt above the limit (stability studies; needs dt)"},

      {"source", "position", "[x, y]", "m", true, "", "inside the domain"},
      {"source", "on_surface", "boolean", "", false, "false",
       "move the source onto the free surface above its x"},
      {"source", "type", "string", "", false, "\"force\"",
       "\"force\", \"velocity\", \"moment\", \"explosion\" or \"double_couple\""},
      {"source", "direction", "[dx, dy]", "", true, "", "force and velocity sources: unit vector"},
      {"source", "amplitude", "number", "N/m, m/s", false, "1",
       "force (N/m) or velocity (m/s) peak"},
      {"source", "moment", "number/[3]", "N m/m", true, "",
       "moment sources: M0, or the tensor for type \"moment\""},
      {"source", "fault_angle", "number", "degrees", true, "",
       "double_couple: the fault plane's angle from +x"},
      {"source", "wavelet", "string", "", false, "\"ricker\"",
       "\"ricker\", \"gaussian\", \"gaussian_derivative\" or \"file\""},
      {"source", "wavelet_file", "string", "", true, "",
       "wavelet = \"file\": two columns, time (s) and value"},
      {"source", "f0", "number", "Hz", true, "", "centre frequency (analytic wavelets)"},
      {"source", "t0", "number", "s", false, "1.2 / f0 (a file: 0)",
       "peak (Ricker, Gaussian), centre, or shift of a file"},

      {"initial_wave", "type", "string", "", true, "",
       "\"rayleigh\", \"plane_p\" or \"plane_s\""},
      {"initial_wave", "f0", "number", "Hz", true, "", "centre frequency"},
      {"initial_wave", "amplitude", "number", "m", false, "1e-3", "peak displacement"},
      {"initial_wave", "x0", "number", "m", true, "", "rayleigh: centre of the packet"},
      {"initial_wave", "cycles", "number", "", false, "2",
       "rayleigh: envelope width in wavelengths, 0.5 to 50"},
      {"initial_wave", "direction", "number", "", false, "1", "rayleigh: 1 (+x) or -1 (-x)"},
      {"initial_wave", "y0", "number", "m", true, "", "plane pulses: height of the centre"},

      {"receiver", "name", "string", "", true, "", "[A-Za-z0-9_.-]+, unique; names NAME.csv"},
      {"receiver", "position", "[x, y]", "m", true, "", "honoured exactly"},
      {"receiver", "on_surface", "boolean", "", false, "false",
       "move the receiver onto the free surface above its x"},
      {"receiver", "quantities", "[string]", "", false, "[]",
       "besides v and u: \"acceleration\", \"strain\", \"pressure\""},

      {"receiver_line", "name", "string", "", true, "", "prefix of the receivers' names"},
      {"receiver_line", "from", "[x, y]", "m", true, "", "the first receiver"},
      {"receiver_line", "to", "[x, y]", "m", true, "", "the end of the line"},
      {"receiver_line", "count", "integer", "", false, "", "receivers from `from` to `to`, 2 to 100000"},
      {"receiver_line", "spacing", "number", "m", false, "", "instead of count: one every spacing m"},
      {"receiver_line", "on_surface", "boolean", "", false, "false",
       "each receiver onto the free surface above its x"},
      {"receiver_line", "quantities", "[string]", "", false, "[]", "as for [[receiver]]"},

      {"boundary", "absorbing", "[string]", "", false,
       "box: []; profile: [\"left\", \"right\", \"bottom\"]",
       "sides with a sponge: \"left\", \"right\", \"bottom\", \"top\" (box)"},
      {"boundary", "width", "number", "m", false, "vp_max / f0", "sponge width"},
      {"boundary", "width_wavelengths", "number", "", false, "1",
       "sponge width in dominant P wavelengths, (0, 20]"},

      {"output", "directory", "string", "", false, "out/<scene file stem>",
       "output directory (--out wins)"},
      {"output", "snapshot_interval", "number", "s", false, "0",
       "ParaView snapshots every this many s (whole steps); 0 = none"},
      {"output", "sample_interval", "number", "s", false, "dt",
       "seismogram sample interval (whole steps)"},
      {"output", "energy_interval", "number", "s", false, "10 dt",
       "energy balance and blow-up check interval"},
      {"output", "snapshot_fields", "[string]", "", false, "[\"velocity\", \"displacement\"]",
       "any of \"velocity\", \"displacement\", \"divergence\", \"curl\""},
      {"output", "seismogram_formats", "[string]", "", false, "[\"csv\"]",
       "besides csv: \"su\", \"sac\""},
      {"output", "remove_time_dispersion", "boolean", "", false, "false",
       "also write seismograms/NAME.tdc.csv without Verlet's time dispersion"},

      {"checkpoint", "every_steps", "integer", "", false, "0",
       "a checkpoint every this many steps; 0 = not by steps"},
      {"checkpoint", "every_minutes", "number", "min", false, "10",
       "a checkpoint every this many minutes of wall time; 0 = not by time"},
      {"checkpoint", "keep_final", "boolean", "", false, "true",
       "keep the final state (checkpoint/final.bin) so that the run can be extended"},
  };
  return keys;
}

std::vector<const SceneKey*> keys_of(const std::string& table) {
  std::vector<const SceneKey*> out;
  for (const SceneKey& k : scene_keys())
    if (table == k.table) out.push_back(&k);
  return out;
}

const SceneKey* find_scene_key(const std::string& table, const std::string& key) {
  for (const SceneKey& k : scene_keys())
    if (table == k.table && key == k.key) return &k;
  return nullptr;
}

bool is_table_key(const SceneKey& k) {
  return std::strcmp(k.type, "table") == 0 || std::strcmp(k.type, "tables") == 0;
}

std::string key_display(const SceneKey& k) {
  if (std::strcmp(k.type, "table") == 0) return "[" + std::string(k.key) + "]";
  if (std::strcmp(k.type, "tables") == 0) return "[[" + std::string(k.key) + "]]";
  return k.key;
}

double default_number(const std::string& table, const std::string& key) {
  const SceneKey& k = entry(table, key);
  char* end = nullptr;
  const double v = std::strtod(k.default_text, &end);
  if (end == k.default_text || *end != '\0')
    throw std::logic_error("the default of scene key '" + table + "." + key + "' is not a number");
  return v;
}

std::string default_string(const std::string& table, const std::string& key) {
  const std::string d = entry(table, key).default_text;
  if (d.size() < 2 || d.front() != '"' || d.back() != '"')
    throw std::logic_error("the default of scene key '" + table + "." + key + "' is not a string");
  return d.substr(1, d.size() - 2);
}

bool default_boolean(const std::string& table, const std::string& key) {
  const std::string d = entry(table, key).default_text;
  if (d != "true" && d != "false")
    throw std::logic_error("the default of scene key '" + table + "." + key + "' is not a boolean");
  return d == "true";
}

std::string closest_word(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string w = lower(word);
  const std::size_t allowed = w.size() <= 5 ? 1 : w.size() <= 11 ? 2 : 3;
  std::string best;
  std::size_t best_d = allowed + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(w, lower(c));
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string scene_key_listing() {
  std::string out =
      "# Every scene key (docs/scene.md): KEY TYPE UNIT DEFAULT MEANING; * = required (in its\n"
      "# table, or for the domain type / source kind it belongs to); N = the index of a [[table]]\n"
      "# from 0, as --set takes it (--set source.0.f0=30); a table's keys follow its [name] line\n";
  std::string current = "-";
  for (const SceneKey& k : scene_keys()) {
    if (std::string(k.table).empty() && is_table_key(k)) continue;  // headed below
    if (current != k.table) {
      current = k.table;
      const SceneKey* t = find_scene_key("", current);
      out += "\n" + (t ? key_display(*t) + (t->required ? " *" : "") + "  " + t->meaning
                       : std::string("(top level)")) + "\n";
    }
    const std::string table = k.table;
    std::string name = table.empty() ? k.key
                                     : table + (is_array_table(table) ? ".N." : ".") + k.key;
    if (k.required) name += " *";
    out += strprintf("%-36s %-10s %-8s %-22s %s\n", name.c_str(), k.type,
                     *k.unit ? k.unit : "-", *k.default_text ? k.default_text : "-", k.meaning);
  }
  return out;
}

}  // namespace hpmseis::app
