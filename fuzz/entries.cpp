#include "fuzz/entries.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "cli/scene.hpp"
#include "core/error.hpp"
#include "geometry/gmsh_domain.hpp"
#include "geometry/profile.hpp"

namespace hpmseis::fuzz {
namespace {

namespace fs = std::filesystem;

/// A private folder under the system's temporary directory, removed at exit.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "hpmseis-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) std::abort();  // no folder: nothing can be tested
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

const fs::path& temp_dir() {
  static const TempDir dir;
  return dir.path();
}

void write_file(const fs::path& file, const void* data, std::size_t size) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();  // the test itself failed, not the reader
}

void write_text(const fs::path& file, const std::string& text) {
  write_file(file, text.data(), text.size());
}

/// Valid files a fuzzed scene may refer to, written once next to it.
const fs::path& scene_dir() {
  static const fs::path dir = [] {
    const fs::path d = temp_dir() / "scene";
    fs::create_directories(d);
    write_text(d / "terrain.csv", "distance,elevation\n0,0\n50,5\n100,0\n");
    write_text(d / "wavelet.csv", "t,s\n0,0\n0.001,1\n0.002,0\n0.003,-1\n0.004,0\n");
    std::string grid = "# x y vp vs rho\n";
    for (int j = 0; j <= 2; ++j)
      for (int i = 0; i <= 2; ++i)
        grid += std::to_string(100 * i) + " " + std::to_string(-50 * j) + " 3000 1700 2400\n";
    write_text(d / "model.txt", grid);
    write_text(d / "model.geo",
               "Point(1)={0,-50,0};Point(2)={100,-50,0};Point(3)={100,0,0};Point(4)={0,0,0};\n"
               "Line(1)={1,2};Line(2)={2,3};Line(3)={3,4};Line(4)={4,1};\n"
               "Curve Loop(1)={1,2,3,4};Plane Surface(1)={1};\n"
               "Physical Curve(\"free_surface\")={3};Physical Curve(\"absorbing\")={1,2,4};\n"
               "Physical Surface(\"rock\")={1};\n");
    return d;
  }();
  return dir;
}

/// Runs `read` and sorts its end: success, an InputError (expected), or a finding (rethrown).
template <class F>
Outcome run(F&& read) {
  Outcome o;
  try {
    read();
    o.accepted = true;
  } catch (const InputError& e) {
    o.message = e.what();
  }
  return o;
}

}  // namespace

Outcome scene(const std::uint8_t* data, std::size_t size) {
  const fs::path file = scene_dir() / "scene.toml";
  write_file(file, data, size);
  std::vector<std::string> overrides;
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (std::size_t a = 0; a < text.size();) {
    std::size_t b = text.find('\n', a);
    if (b == std::string::npos) b = text.size();
    if (text.compare(a, 5, "#set ") == 0 && b > a + 5) overrides.push_back(text.substr(a + 5, b - a - 5));
    a = b + 1;
  }
  return run([&] { app::load_scene(file.string(), overrides); });
}

Outcome profile(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    fs::create_directories(temp_dir() / "profile");
    return temp_dir() / "profile";
  }();
  const fs::path file = dir / "terrain.csv";
  write_file(file, data, size);
  const Outcome o = run([&] {
    geometry::ProfileDomainSpec spec;
    spec.file = file.string();
    const geometry::Profile p = geometry::read_profile(spec.file, spec.format);
    // A domain the scene checks would allow: a bottom a quarter of the width below the lowest
    // point, 40 spacings across.
    double lowest = p.points.front().y;
    for (const Vec2& v : p.points) lowest = std::min(lowest, v.y);
    const double width = p.points.back().x - p.points.front().x;
    spec.bottom = lowest - 0.25 * width;
    spec.spacing = width / 40.0;
    geometry::make_profile_domain(spec, {});
    spec.interpolation = geometry::Interpolation::spline;
    geometry::make_profile_domain(spec, {});
  });
  // Other columns and kilometres: the same reader on another path; only a crash counts here.
  run([&] { geometry::read_profile(file.string(), geometry::ProfileFormat{2, 3, 1000.0}); });
  return o;
}

Outcome gmsh(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    fs::create_directories(temp_dir() / "gmsh");
    return temp_dir() / "gmsh";
  }();
  const std::string head(reinterpret_cast<const char*>(data), std::min<std::size_t>(size, 64));
  const fs::path file = dir / (head.find("$MeshFormat") != std::string::npos ? "model.msh" : "model.geo");
  write_file(file, data, size);
  return run([&] { geometry::read_gmsh_domain(file.string(), {"rock", "sediment", "granite"}, 1.0); });
}

Entry entry(const std::string& target) {
  if (target == "scene") return &scene;
  if (target == "profile") return &profile;
  if (target == "gmsh") return &gmsh;
  return nullptr;
}

}  // namespace hpmseis::fuzz
