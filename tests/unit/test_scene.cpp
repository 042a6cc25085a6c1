// Strict scene parsing: every error names the file and line (or the --set) and the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "cli/scene.hpp"
#include "cli/scene_keys.hpp"
#include "core/error.hpp"
#include "tests/support/temp_files.hpp"

using hpmseis::InputError;
using hpmseis::app::load_scene;
using hpmseis::app::Scene;

namespace {

const char* kGood = R"(title = "t"
[domain]
type = "box"
xmin = 0.0
xmax = 100.0
ymin = -100.0
ymax = 0
[[material]]
name = "rock"
vp = 4000
vs = 2310.0
rho = 2700.0
[particles]
spacing = 1.0
[time]
duration = 0.1
[[source]]
position = [50.0, -50.0]
direction = [0.0, 1.0]
f0 = 40.0
[[receiver]]
name = "R1"
position = [60.0, -40.0]
)";

std::string write_scene(const std::string& name, const std::string& text) {
  return hpmseis::testing::write_temp_file("scene", "hpmseis_test_" + name + ".toml", text);
}

/// The InputError message of loading `text` with `sets`.
std::string error_of(const std::string& name, const std::string& text,
                     const std::vector<std::string>& sets = {}) {
  try {
    load_scene(write_scene(name, text), sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto p = s.find(a);
  EXPECT_NE(p, std::string::npos) << a;
  return s.replace(p, a.size(), b);
}

}  // namespace

TEST(Scene, ReadsTheContractKeysWithDefaults) {
  const Scene s = load_scene(write_scene("good", kGood), {});
  EXPECT_EQ(s.title, "t");
  EXPECT_DOUBLE_EQ(s.box.xmax, 100.0);
  EXPECT_DOUBLE_EQ(s.materials[0].vp, 4000.0);  // integer accepted for a number
  EXPECT_DOUBLE_EQ(s.spacing, 1.0);
  EXPECT_DOUBLE_EQ(s.hpm.influence_radius, 1.9);
  EXPECT_DOUBLE_EQ(s.hpm.artificial_force_ratio, 0.5);
  EXPECT_FALSE(s.time.dt.has_value());
  EXPECT_DOUBLE_EQ(s.sources[0].amplitude, 1.0);
  EXPECT_DOUBLE_EQ(s.sources[0].wavelet.t0, 1.2 / 40.0);
  EXPECT_EQ(s.receivers[0].name, "R1");
  EXPECT_EQ(s.output_directory, "out/hpmseis_test_good");
}

TEST(Scene, SetOverridesAnyKeyByDottedPath) {
  const Scene s = load_scene(write_scene("set", kGood),
                             {"particles.spacing=0.5", "hpm.stabiliser=kondo", "hpm.artificial_force=0.25",
                              "source.0.f0=100", "time.duration=0.2", "receiver.0.name=X",
                              "output.directory=somewhere"});
  EXPECT_DOUBLE_EQ(s.spacing, 0.5);
  EXPECT_DOUBLE_EQ(s.hpm.artificial_force_ratio, 0.25);
  EXPECT_DOUBLE_EQ(s.sources[0].wavelet.f0, 100.0);
  EXPECT_DOUBLE_EQ(s.sources[0].wavelet.t0, 0.012);  // default follows the new f0
  EXPECT_DOUBLE_EQ(s.time.duration, 0.2);
  EXPECT_EQ(s.receivers[0].name, "X");
  EXPECT_EQ(s.output_directory, "somewhere");
}

TEST(Scene, UnknownKeyNamesFileLineKeyAndSuggestion) {
  const std::string msg = error_of("unknown", replace(kGood, "vs = 2310.0", "vss = 2310.0"));
  // 'vs' is now missing too, but the typo is what is reported, at its own line
  EXPECT_NE(msg.find("hpmseis_test_unknown.toml:11:1: material.0.vss: unknown key in "
                     "[[material]] 0 (did you mean 'vs'?)"),
            std::string::npos) << msg;
  const std::string extra = error_of("extra", replace(kGood, "vs = 2310.0", "vs = 2310.0\nvsx = 1"));
  EXPECT_NE(extra.find("hpmseis_test_extra.toml:12:1: material.0.vsx: unknown key"),
            std::string::npos) << extra;
  EXPECT_NE(extra.find("did you mean 'vs'?"), std::string::npos) << extra;
  const std::string table = error_of("table", std::string(kGood) + "[sponge]\nwidth = 3\n");
  EXPECT_NE(table.find(":24:2: sponge: unknown table [sponge] in the scene; known keys: title, "
                       "domain,"),
            std::string::npos) << table;
  EXPECT_EQ(table.find("did you mean"), std::string::npos) << table;  // nothing close
}

TEST(Scene, TyposAreReportedWithTheClosestKeyIgnoringCase) {
  // A key in the wrong case, a table without its s: the typo, not the missing key.
  const std::string vs = error_of("typo_vs", replace(kGood, "vs = 2310.0", "Vs = 2310.0"));
  EXPECT_NE(vs.find("hpmseis_test_typo_vs.toml:11:1: material.0.Vs: unknown key in [[material]] 0 "
                    "(did you mean 'vs'?)"),
            std::string::npos) << vs;
  const std::string table = error_of("typo_table", replace(kGood, "[particles]", "[particle]"));
  EXPECT_NE(table.find("hpmseis_test_typo_table.toml:13:2: particle: unknown table [particle] in "
                       "the scene (did you mean [particles]?)"),
            std::string::npos) << table;
  const std::string arrays = error_of("typo_array", replace(kGood, "[[source]]", "[[sources]]"));
  EXPECT_NE(arrays.find("sources: unknown table [[sources]] in the scene (did you mean "
                        "[[source]]?)"),
            std::string::npos) << arrays;
  const std::string domain = error_of("typo_domain", replace(kGood, "xmax = 100.0", "XMax = 100.0"));
  EXPECT_NE(domain.find(":5:1: domain.XMax: unknown key in [domain] (did you mean 'xmax'?)"),
            std::string::npos) << domain;
  // A key of the key table that does not apply to this domain type is unknown there.
  const std::string other = error_of("other_type", replace(kGood, "ymax = 0", "ymax = 0\nbottom = -5"));
  EXPECT_NE(other.find("domain.bottom: unknown key in [domain]; known keys: type, xmin, xmax, "
                       "ymin, ymax"),
            std::string::npos) << other;
}

TEST(Scene, SetNamesItselfForWhatItCreated) {
  // --set foo.bar=1 creates the table foo: the error names the --set, not the scene file.
  const std::string msg = error_of("set_foo", kGood, {"foo.bar=1"});
  EXPECT_EQ(msg.rfind("--set foo.bar=1: foo: unknown table [foo] in the scene", 0), 0u) << msg;
  const std::string key = error_of("set_key", kGood, {"particles.spacng=2"});
  EXPECT_EQ(key.rfind("--set particles.spacng=2: particles.spacng: unknown key", 0), 0u) << key;
}

TEST(Scene, SetTrimsBlanksAroundKeyAndValue) {
  const Scene s = load_scene(write_scene("set_blanks", kGood),
                             {" time.duration = 0.2 ", "receiver.0.name =  X", "particles.spacing= 0.5"});
  EXPECT_DOUBLE_EQ(s.time.duration, 0.2);
  EXPECT_EQ(s.receivers[0].name, "X");
  EXPECT_DOUBLE_EQ(s.spacing, 0.5);
  EXPECT_NE(error_of("set_empty", kGood, {" = 3"}).find("expected KEY=VALUE"), std::string::npos);
}

TEST(Scene, AbsorbingSidesAreCheckedWithTheirLine) {
  const std::string msg =
      error_of("absorbing", std::string(kGood) + "[boundary]\nabsorbing = [\"left\", \"Bottom\"]\n");
  EXPECT_NE(msg.find("hpmseis_test_absorbing.toml:25:13: boundary.absorbing: 'Bottom' is not a "
                     "side of a box domain (did you mean \"bottom\"?); use any of \"left\", "
                     "\"right\", \"bottom\", \"top\""),
            std::string::npos) << msg;
  const std::string twice =
      error_of("absorbing2", std::string(kGood) + "[boundary]\nabsorbing = [\"left\", \"left\"]\n");
  EXPECT_NE(twice.find(":25:13: boundary.absorbing: side 'left' is listed twice"),
            std::string::npos) << twice;
}

TEST(Scene, UnitSlipsInMaterialsAreErrorsThatNameTheUnit) {
  auto error_with = [](const char* name, const std::vector<std::string>& sets) {
    return error_of(name, kGood, sets);
  };
  EXPECT_NE(error_with("rho_gcc", {"material.0.rho=2.7"}).find(
                "--set material.0.rho=2.7: material.0.rho: rho = 2.7 kg/m^3 lies outside [100, "
                "25000] kg/m^3, the densities of ground materials (water 1000, rocks 2000-3300 "
                "kg/m^3); it looks like g/cm^3: use 2700 kg/m^3"),
            std::string::npos);
  EXPECT_NE(error_with("vp_kms", {"material.0.vp=4", "material.0.vs=2.31"}).find(
                "material.0.vp: vp = 4 m/s is below 10 m/s, slower than any ground (the softest "
                "soils have vs of some 20 m/s); it looks like km/s: use 4000 m/s"),
            std::string::npos);
  EXPECT_NE(error_with("vs_kms", {"material.0.vs=2.31"}).find(
                "material.0.vs: vs = 2.31 m/s is below 10 m/s, slower than any ground (the softest "
                "soils have vs of some 20 m/s); it looks like km/s: use 2310 m/s"),
            std::string::npos);
  EXPECT_NE(error_with("vp_cms", {"material.0.vp=400000", "material.0.vs=231000"}).find(
                "material.0.vp: vp = 400000 m/s is above 20000 m/s, faster than anything in the "
                "Earth (at most about 14 km/s); it looks like cm/s: use 4000 m/s"),
            std::string::npos);
  EXPECT_NE(error_with("rho_big", {"material.0.rho=2.7e6"}).find(
                "rho = 2.7e+06 kg/m^3 lies outside [100, 25000] kg/m^3, the densities of ground "
                "materials (water 1000, rocks 2000-3300 kg/m^3); check the units (kg/m^3)"),
            std::string::npos);
  // The edges of the plausible ranges, and a fluid (vs = 0), are accepted.
  EXPECT_NO_THROW(load_scene(write_scene("edges", kGood),
                             {"material.0.rho=100", "material.0.vp=20000", "material.0.vs=10"}));
  EXPECT_NO_THROW(load_scene(write_scene("fluid", kGood), {"material.0.vs=0", "material.0.vp=1500",
                                                           "material.0.rho=1000"}));
}

TEST(Scene, UnitSlipsInAGriddedModelNameTheNode) {
  const std::string grid = hpmseis::testing::write_temp_file(
      "scene", "hpmseis_test_grid_gcc.txt",
      "# x y vp vs rho\n0 -100 4000 2310 2.7\n100 -100 4000 2310 2.7\n0 0 4000 2310 2.7\n"
      "100 0 4000 2310 2.7\n");
  std::string text = replace(kGood, "vp = 4000\nvs = 2310.0\nrho = 2700.0", "grid = \"" + grid + "\"");
  const std::string msg = error_of("grid_gcc", text);
  EXPECT_NE(msg.find("material.0.grid: " + grid + ": the node at (0, -100) m has rho = 2.7 kg/m^3 "
                     "lies outside [100, 25000] kg/m^3"),
            std::string::npos) << msg;
  EXPECT_NE(msg.find("it looks like g/cm^3: use 2700 kg/m^3; fix the file's units"),
            std::string::npos) << msg;
}

TEST(Scene, WaveletsCutOffAtTheStartAreWarnedAbout) {
  // The default t0 = 1.2 / f0 starts every analytic wavelet at rest: no warning.
  for (const char* w : {"ricker", "gaussian", "gaussian_derivative"}) {
    const Scene s = load_scene(write_scene("w_default", kGood), {std::string("source.0.wavelet=") + w});
    EXPECT_TRUE(s.warnings.empty()) << w << ": " << (s.warnings.empty() ? "" : s.warnings[0]);
  }
  const Scene ricker = load_scene(write_scene("w_t0", kGood), {"source.0.t0=0"});
  ASSERT_EQ(ricker.warnings.size(), 1u);
  EXPECT_EQ(ricker.warnings[0].rfind("--set source.0.t0=0: source.0.t0: the \"ricker\" wavelet "
                                     "reaches 1 of its peak before t = 0 (t0 = 0 s), where it is "
                                     "cut off",
                                     0),
            0u) << ricker.warnings[0];
  EXPECT_NE(ricker.warnings[0].find("use t0 >= 0.03 s (1.2 / f0, the default)"), std::string::npos);
  // |s| = 1e-3 of the peak is the limit: at t = 0 the Ricker is at 1.04e-3 of it for
  // t0 = 0.996 / f0 and at 9.7e-4 for t0 = 1 / f0 (its side lobe is past by then).
  EXPECT_EQ(load_scene(write_scene("w_lim1", kGood), {"source.0.t0=0.0249"}).warnings.size(), 1u);
  EXPECT_TRUE(load_scene(write_scene("w_lim2", kGood), {"source.0.t0=0.025"}).warnings.empty());
  // The Gaussian's derivative is 0 at its centre, but its first lobe before t = 0 is cut off.
  EXPECT_EQ(load_scene(write_scene("w_gd", kGood),
                       {"source.0.wavelet=gaussian_derivative", "source.0.t0=0"}).warnings.size(),
            1u);
}

namespace {

/// A Ricker of 100 Hz peaking at t_peak, sampled every 0.1 ms from `start` to `start` +
/// `span`, times multiplied by `scale` (1000: written in ms).
std::string ricker_file(const std::string& name, double start, double span, double t_peak,
                        double scale = 1.0) {
  std::string text = "# t, s\n";
  for (double t = start; t <= start + span + 1e-12; t += 1e-4) {
    const double a = M_PI * M_PI * 100.0 * 100.0 * (t - t_peak) * (t - t_peak);
    text += std::to_string(t * scale) + "," + std::to_string((1.0 - 2.0 * a) * std::exp(-a)) + "\n";
  }
  return hpmseis::testing::write_temp_file("scene", name, text);
}

std::string file_source(const std::string& file) {
  return replace(kGood, "f0 = 40.0", "wavelet = \"file\"\nwavelet_file = \"" + file + "\"");
}

}  // namespace

TEST(Scene, WaveletFilesInTheWrongUnitsOrPlaceAreCaught) {
  // Times in ms: a 24 ms wavelet becomes 24 s in a 0.1 s run.
  const std::string ms = error_of("wf_ms", file_source(ricker_file("w_ms.csv", 0.0, 0.024, 0.012, 1000.0)));
  EXPECT_NE(ms.find("source.0.wavelet_file: "), std::string::npos) << ms;
  EXPECT_NE(ms.find("w_ms.csv spans 24 s, 240 times the run's 0.1 s: its times look like "
                    "milliseconds"),
            std::string::npos) << ms;
  // Starts after the end of the run: the source never acts.
  const std::string late = error_of("wf_late", file_source(ricker_file("w_late.csv", 0.15, 0.024, 0.162)));
  EXPECT_NE(late.find("source.0.wavelet_file: the wavelet starts at t = 0.15 s (its first sample "
                      "at 0.15 s + t0 = 0 s), after the end of the run at 0.1 s"),
            std::string::npos) << late;
  // Longer than the run, and starting at 40 % of it: two warnings.
  const Scene longer = load_scene(write_scene("wf_long", file_source(ricker_file("w_long.csv", 0.04, 0.12, 0.1))), {});
  ASSERT_EQ(longer.warnings.size(), 2u);
  EXPECT_NE(longer.warnings[0].find(":21:16: source.0.wavelet_file: "), std::string::npos)
      << longer.warnings[0];
  EXPECT_NE(longer.warnings[0].find("w_long.csv lasts 0.12 s, longer than the run (0.1 s)"),
            std::string::npos) << longer.warnings[0];
  EXPECT_NE(longer.warnings[1].find("w_long.csv starts at t = 0.04 s (40 % of the run): the source "
                                    "is silent until then"),
            std::string::npos) << longer.warnings[1];
  // Its times start before 0 with the peak at 0: cut off, shift with t0 = 0.012 s.
  const Scene early = load_scene(write_scene("wf_early", file_source(ricker_file("w_early.csv", -0.012, 0.024, 0.0))), {});
  ASSERT_EQ(early.warnings.size(), 1u);
  EXPECT_NE(early.warnings[0].find("source.0.wavelet_file: the wavelet reaches 1 of its peak "
                                   "before t = 0, where it is cut off: the run starts it "
                                   "abruptly; shift it with t0 = 0.012 s"),
            std::string::npos) << early.warnings[0];
  // A file at 0 .. 24 ms in the 0.1 s run: nothing to say.
  EXPECT_TRUE(load_scene(write_scene("wf_ok", file_source(ricker_file("w_ok.csv", 0.0, 0.024, 0.012))), {})
                  .warnings.empty());
}

TEST(Scene, DefaultsComeFromTheKeyTable) {
  const Scene s = load_scene(write_scene("defaults", kGood), {});
  EXPECT_DOUBLE_EQ(s.hpm.influence_radius, hpmseis::app::default_number("particles", "influence_radius"));
  EXPECT_DOUBLE_EQ(s.hpm.artificial_force_ratio, hpmseis::app::default_number("hpm", "artificial_force"));
  EXPECT_DOUBLE_EQ(s.time.safety, hpmseis::app::default_number("time", "safety"));
  EXPECT_EQ(s.fdm_order, 4);
  EXPECT_DOUBLE_EQ(s.checkpoint_every_minutes, 10.0);
  EXPECT_EQ(s.hpm.active_region, hpmseis::app::default_boolean("hpm", "active_region"));
  EXPECT_THROW(hpmseis::app::default_number("time", "dt"), std::logic_error);  // not a constant
}

TEST(Scene, WrongTypesAndMissingKeysAreErrors) {
  EXPECT_NE(error_of("type", replace(kGood, "vp = 4000", "vp = \"fast\"")).find(
                ":10:6: material.0.vp: expected a number, found a string"),
            std::string::npos);
  EXPECT_NE(error_of("pos", replace(kGood, "position = [60.0, -40.0]", "position = 3")).find(
                "receiver.0.position: expected two numbers [x, y]"),
            std::string::npos);
  EXPECT_NE(error_of("nodomain", replace(kGood, "[domain]", "[domainx]")).find(
                "domainx: unknown table [domainx] in the scene (did you mean [domain]?)"),
            std::string::npos);
  EXPECT_NE(error_of("nodomain2", replace(replace(kGood, "[domain]", "[ground]"), "type = \"box\"", "")).find(
                "ground: unknown table [ground] in the scene; known keys"),
            std::string::npos);
  EXPECT_NE(error_of("nosrc", replace(kGood, "f0 = 40.0", "")).find(
                "[[source]] 0 lacks the required key 'f0'"),
            std::string::npos);
  EXPECT_NE(error_of("bool", std::string(kGood) + "[hpm]\nnonlinear = 1\n").find(
                "hpm.nonlinear: expected true or false"),
            std::string::npos);
}

TEST(Scene, NonPhysicalMaterialsAreRejected) {
  EXPECT_NE(error_of("vp0", kGood, {"material.0.vp=0"}).find("the P-wave speed must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of("rho", kGood, {"material.0.rho=-1"}).find("the density must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of("vsneg", kGood, {"material.0.vs=-5"}).find("the S-wave speed must be >= 0"),
            std::string::npos);
  EXPECT_NE(error_of("vsvp", kGood, {"material.0.vs=4000"}).find("is not below vp"),
            std::string::npos);
  EXPECT_NE(error_of("bulk", kGood, {"material.0.vs=3900"}).find("negative bulk modulus"),
            std::string::npos);
  const std::string msg = error_of("vsvp2", kGood, {"material.0.vs=4000"});
  EXPECT_EQ(msg.rfind("--set material.0.vs=4000: material.0.vs: vs = 4000 m/s is not below vp", 0), 0u) << msg;
}

TEST(Scene, BadOverridesAreErrors) {
  EXPECT_NE(error_of("o1", kGood, {"particles.spacing"}).find("expected KEY=VALUE"),
            std::string::npos);
  EXPECT_NE(error_of("o2", kGood, {"source.2.f0=3"}).find("'source' has only 1 entries"),
            std::string::npos);
  EXPECT_NE(error_of("o3", kGood, {"particles.spacng=2"}).find(
                "--set particles.spacng=2: particles.spacng: unknown key in [particles] "
                "(did you mean 'spacing'?)"),
            std::string::npos);
  EXPECT_NE(error_of("o4", kGood, {"source.f0=3"}).find("give an index"), std::string::npos);
}

TEST(Scene, OtherValuesAreChecked) {
  EXPECT_NE(error_of("v1", kGood, {"source.0.direction=[1.0, 1.0]"}).find("must be a unit vector"),
            std::string::npos);
  EXPECT_NE(error_of("v2", kGood, {"receiver.0.name=\"a b\""}).find("may only contain"),
            std::string::npos);
  EXPECT_NE(error_of("v3", kGood, {"time.duration=-1"}).find("time.duration: must be > 0 s"),
            std::string::npos);
  EXPECT_NE(error_of("v4", kGood, {"domain.type=gmsh"}).find("[domain] lacks the required key 'file'"),
            std::string::npos);
  EXPECT_NE(error_of("v4b", kGood, {"domain.type=plane"}).find("unknown domain type"),
            std::string::npos);
  EXPECT_NE(error_of("v5", kGood, {"hpm.weight=gauss"}).find("unknown weight 'gauss'"),
            std::string::npos);
  EXPECT_NE(error_of("v6", std::string(kGood) + "[boundary]\nwidth = 50.0\n").find(
                "boundary.width: is set but no side is absorbing"),
            std::string::npos);
  EXPECT_NE(error_of("v7", std::string(kGood) + "[[receiver]]\nname = \"R1\"\nposition = [1.0, -1.0]\n")
                .find("is used twice"),
            std::string::npos);
}

TEST(Scene, ReceiverLineAndQuantitiesErrorsNameTheKey) {
  const std::string line = "[[receiver_line]]\nname = \"L\"\nfrom = [10.0, -5.0]\nto = [90.0, -5.0]\n";
  EXPECT_NE(error_of("rl_both", std::string(kGood) + line + "count = 5\nspacing = 10.0\n")
                .find("receiver_line.0.spacing: give either count"),
            std::string::npos);
  EXPECT_NE(error_of("rl_none", std::string(kGood) + line).find("lacks the required key 'count'"),
            std::string::npos);
  EXPECT_NE(error_of("rl_one", std::string(kGood) + line + "count = 1\n")
                .find("receiver_line.0.count: must be a whole number from 2"),
            std::string::npos);
  EXPECT_NE(error_of("rl_dup", std::string(kGood) + line + "count = 2\n" + line + "count = 3\n")
                .find("receiver name 'L1' of this line is used twice"),
            std::string::npos);
  const std::string q = error_of("rl_q", std::string(kGood) + "quantities = [\"acceleration\", \"stress\"]\n");
  EXPECT_NE(q.find("receiver.0.quantities: unknown quantity \"stress\""), std::string::npos) << q;
  // 80 m every 10 m: both ends, 9 receivers L1 ... L9 at y = -5.
  const Scene s = load_scene(write_scene("rl_ok", std::string(kGood) + line + "spacing = 10.0\n"), {});
  ASSERT_EQ(s.receivers.size(), 10u);
  EXPECT_EQ(s.receivers[9].name, "L9");
  EXPECT_DOUBLE_EQ(s.receivers[9].position.x, 90.0);
  EXPECT_DOUBLE_EQ(s.receivers[5].position.x, 50.0);
  EXPECT_EQ(s.receivers[5].position.y, -5.0);
}
