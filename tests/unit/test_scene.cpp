// Strict scene parsing: every error names the file and line (or the --set) and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli/scene.hpp"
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
                             {"particles.spacing=0.5", "hpm.artificial_force=0.25",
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
  EXPECT_NE(msg.find("hpmseis_test_unknown.toml:"), std::string::npos) << msg;
  // 'vs' is now missing: the first error found is the missing key, on the table's line
  EXPECT_NE(msg.find("lacks the required key 'vs'"), std::string::npos) << msg;
  const std::string extra = error_of("extra", replace(kGood, "vs = 2310.0", "vs = 2310.0\nvsx = 1"));
  EXPECT_NE(extra.find("hpmseis_test_extra.toml:12:1: material.0.vsx: unknown key"),
            std::string::npos) << extra;
  EXPECT_NE(extra.find("did you mean 'vs'?"), std::string::npos) << extra;
  const std::string table = error_of("table", std::string(kGood) + "[sponge]\nwidth = 3\n");
  EXPECT_NE(table.find(":24:2: sponge: unknown key in the scene"), std::string::npos) << table;
}

TEST(Scene, WrongTypesAndMissingKeysAreErrors) {
  EXPECT_NE(error_of("type", replace(kGood, "vp = 4000", "vp = \"fast\"")).find(
                ":10:6: material.0.vp: expected a number, found a string"),
            std::string::npos);
  EXPECT_NE(error_of("pos", replace(kGood, "position = [60.0, -40.0]", "position = 3")).find(
                "receiver.0.position: expected two numbers [x, y]"),
            std::string::npos);
  EXPECT_NE(error_of("nodomain", replace(kGood, "[domain]", "[domainx]")).find(
                "lacks the required key 'domain'"),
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
