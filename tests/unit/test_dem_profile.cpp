// DEM cross-sections: GeoTIFFs written here with GDAL from analytic elevation fields, sampled
// back along straight lines (projected CRS) and geodesics (geographic CRS). References:
// Euclidean distances, PROJ's geodesic routines, and an independent Simpson quadrature of the
// WGS84 meridian arc.
#include <gdal_priv.h>
#include <geodesic.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "cli/profile_command.hpp"
#include "core/error.hpp"
#include "geometry/dem_profile.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;
using geometry::dem_cross_section;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kWgs84A = 6378137.0, kWgs84F = 1.0 / 298.257223563;

// One directory per process (ctest runs the test cases of this file concurrently), removed at exit.
fs::path scratch() { return hpmseis::testing::scratch_dir("dem_profile"); }

struct RasterSpec {
  int width = 0, height = 0;
  double gt[6] = {0, 1, 0, 0, 0, 1};
  int epsg = 0;     ///< 0: no CRS (unless crs is given)
  std::string crs;  ///< any SetFromUserInput text, e.g. "EPSG:2236+6360"
  std::function<double(double x, double y)> field;  ///< elevation at CRS point (x, y)
  bool has_nodata = false;
  double nodata = -9999.0;
  std::function<bool(int i, int j)> is_nodata;  ///< pixels set to nodata
  bool pixel_is_point = false;
  GDALDataType type = GDT_Float64;
};

/// Writes a GeoTIFF (Float64 unless told) whose pixel (i, j) holds the field at its centre (i + 0.5, j + 0.5).
std::string write_raster(const std::string& name, const RasterSpec& s) {
  GDALAllRegister();
  const std::string path = (scratch() / name).string();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds = drv->Create(path.c_str(), s.width, s.height, 1, s.type, nullptr);
  if (!ds) throw std::runtime_error("cannot create " + path);
  if (s.pixel_is_point) ds->SetMetadataItem(GDALMD_AREA_OR_POINT, GDALMD_AOP_POINT);
  double gt[6];
  std::copy(s.gt, s.gt + 6, gt);
  ds->SetGeoTransform(gt);
  if (s.epsg || !s.crs.empty()) {
    OGRSpatialReference srs;
    if (s.crs.empty()) srs.importFromEPSG(s.epsg);
    else srs.SetFromUserInput(s.crs.c_str());
    ds->SetSpatialRef(&srs);
  }
  std::vector<double> z(static_cast<std::size_t>(s.width) * s.height);
  for (int j = 0; j < s.height; ++j)
    for (int i = 0; i < s.width; ++i) {
      const double P = i + 0.5, L = j + 0.5;
      const double x = gt[0] + gt[1] * P + gt[2] * L, y = gt[3] + gt[4] * P + gt[5] * L;
      const bool nd = s.is_nodata && s.is_nodata(i, j);
      z[static_cast<std::size_t>(j) * s.width + i] = nd ? s.nodata : s.field(x, y);
    }
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (s.has_nodata) band->SetNoDataValue(s.nodata);
  if (band->RasterIO(GF_Write, 0, 0, s.width, s.height, z.data(), s.width, s.height, GDT_Float64,
                     0, 0, nullptr) != CE_None)
    throw std::runtime_error("cannot write " + path);
  GDALClose(GDALDataset::ToHandle(ds));
  return path;
}

// UTM 33N, 10 m pixels, x 500000..502000, y 5000000..5001000 (north up).
constexpr double kX0 = 500000.0, kY0 = 5000000.0;
double planar(double x, double y) { return 100.0 + 0.01 * (x - kX0) - 0.02 * (y - kY0); }
double wavy(double x, double y) { return planar(x, y) + 5.0 * std::sin((x - kX0) / 300.0); }

RasterSpec utm_spec(std::function<double(double, double)> f) {
  RasterSpec s;
  s.width = 200;
  s.height = 100;
  const double gt[6] = {kX0, 10.0, 0.0, kY0 + 1000.0, 0.0, -10.0};
  std::copy(gt, gt + 6, s.gt);
  s.epsg = 32633;
  s.field = std::move(f);
  return s;
}

const std::string& planar_tif() {
  static const std::string p = write_raster("planar.tif", utm_spec(planar));
  return p;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError thrown)";
}

/// Checks distances k step (last = |b - a|) and elevations of a straight-line profile.
void check_straight(const geometry::DemCrossSection& p, Vec2 a, Vec2 b, double step,
                    const std::function<double(double, double)>& f, double tol) {
  const double len = norm(b - a);
  EXPECT_FALSE(p.geographic);
  EXPECT_NEAR(p.length, len, 1e-9 * len);
  ASSERT_EQ(p.points.size(), static_cast<std::size_t>(std::ceil(len / step)) + 1);
  double worst = 0.0;
  for (std::size_t k = 0; k < p.points.size(); ++k) {
    const bool last = k + 1 == p.points.size();
    const double d = last ? len : static_cast<double>(k) * step;
    EXPECT_NEAR(p.points[k].distance, d, 1e-9) << k;
    const Vec2 q = last ? b : a + (d / len) * (b - a);
    worst = std::max(worst, std::abs(p.points[k].elevation - f(q.x, q.y)));
  }
  EXPECT_LE(worst, tol);
  EXPECT_EQ(p.points.front().distance, 0.0);
  EXPECT_EQ(p.points.back().distance, p.length);
  EXPECT_NEAR(p.points.back().elevation, f(b.x, b.y), tol);  // the last point is b
}

}  // namespace

TEST(DemProfile, ProjectedPlanarFieldIsExactIncludingEdgesAndCorners) {
  // From the raster's lower-left corner (outer half pixel: linear extrapolation) to inside.
  const Vec2 a{kX0, kY0}, b{kX0 + 1876.5, kY0 + 921.2};
  const auto p = dem_cross_section(planar_tif(), a, b, 7.0);
  EXPECT_NE(p.crs_name.find("UTM zone 33N"), std::string::npos) << p.crs_name;
  EXPECT_NE(p.crs_name.find("EPSG:32633"), std::string::npos) << p.crs_name;
  check_straight(p, a, b, 7.0, planar, 1e-9);
  // Along the top edge (y on the raster boundary), right to left, to the top-right corner.
  const Vec2 c{kX0 + 2000.0, kY0 + 1000.0}, d{kX0 + 3.0, kY0 + 1000.0};
  check_straight(dem_cross_section(planar_tif(), c, d, 13.0), c, d, 13.0, planar, 1e-9);
}

TEST(DemProfile, ProjectedCurvedFieldWithinBilinearError) {
  const std::string tif = write_raster("wavy.tif", utm_spec(wavy));
  const Vec2 a{kX0 + 123.4, kY0 + 77.7}, b{kX0 + 1876.5, kY0 + 921.2};
  const auto p = dem_cross_section(tif, a, b, 3.0);
  // Bilinear error <= h^2/8 max|z_xx| = 10^2/8 * 5/300^2 = 6.944e-4 m (z is linear in y).
  check_straight(p, a, b, 3.0, wavy, 6.95e-4);
  double worst = 0.0;
  for (const auto& q : p.points) {
    const Vec2 x = a + (q.distance / p.length) * (b - a);
    worst = std::max(worst, std::abs(q.elevation - wavy(x.x, x.y)));
  }
  std::printf("curved field: %zu points, largest |z - z_exact| = %.3e m (bound 6.944e-4 m)\n",
              p.points.size(), worst);
  EXPECT_GT(worst, 1e-5);  // the sine is really there: the test would notice nearest-pixel sampling
}

TEST(DemProfile, DistanceMultipleOfStepHasNoSliverInterval) {
  const Vec2 a{kX0 + 100.0, kY0 + 500.0}, b{kX0 + 1100.0, kY0 + 500.0};
  const auto p = dem_cross_section(planar_tif(), a, b, 0.1);  // 1000 / 0.1 = 1e4 (rounded)
  ASSERT_EQ(p.points.size(), 10001u);
  EXPECT_NEAR(p.points[9999].distance, 999.9, 1e-9);
  EXPECT_EQ(p.points.back().distance, 1000.0);
}

TEST(DemProfile, RotatedGeotransformIsSupported) {
  // Pixel axes rotated by 30 degrees: x = x0 + P h cos + L h sin, y = y0 + P h sin - L h cos.
  RasterSpec s = utm_spec(planar);
  const double th = 30.0 * kPi / 180.0, h = 10.0;
  const double gt[6] = {kX0, h * std::cos(th), h * std::sin(th), kY0 + 1000.0, h * std::sin(th),
                        -h * std::cos(th)};
  std::copy(gt, gt + 6, s.gt);
  const std::string tif = write_raster("rotated.tif", s);
  auto at = [&](double P, double L) {
    return Vec2{gt[0] + gt[1] * P + gt[2] * L, gt[3] + gt[4] * P + gt[5] * L};
  };
  const Vec2 a = at(20.3, 30.7), b = at(150.2, 80.1);
  check_straight(dem_cross_section(tif, a, b, 5.0), a, b, 5.0, planar, 1e-9);
  // A point inside the rotated raster's bounding box but outside the raster itself.
  const std::string m = message_of([&] { dem_cross_section(tif, at(-5, 10), b, 5.0); });
  EXPECT_NE(m.find("outside the raster"), std::string::npos) << m;
}

TEST(DemProfile, FeetCrsGivesMetres) {
  // NAD83 / Florida East (ftUS) + NAVD88 height (ftUS): coordinates and heights in US feet.
  const double ft = 1200.0 / 3937.0;  // m per US survey foot
  RasterSpec s;
  s.width = 100;
  s.height = 100;
  const double gt[6] = {600000.0, 20.0, 0.0, 700000.0, 0.0, -20.0};
  std::copy(gt, gt + 6, s.gt);
  s.crs = "EPSG:2236+6360";
  s.field = [](double x, double y) { return 50.0 + 0.1 * (x - 600000.0) + 0.05 * (y - 698000.0); };
  const std::string tif = write_raster("ftus.tif", s);
  const Vec2 a{600100.0, 698100.0}, b{601700.0, 699300.0};  // 2000 ft apart
  const auto p = dem_cross_section(tif, a, b, 30.0);
  EXPECT_NEAR(p.length, 2000.0 * ft, 1e-9);
  ASSERT_EQ(p.points.size(), static_cast<std::size_t>(std::ceil(2000.0 * ft / 30.0)) + 1);
  for (const auto& q : p.points) {
    const Vec2 x = a + (q.distance / p.length) * (b - a);
    EXPECT_NEAR(q.elevation, s.field(x.x, x.y) * ft, 1e-9);
  }
}

TEST(DemProfile, PixelIsPointGeoTiffGivesTheSameProfile) {
  // GDAL turns the GeoTIFF's pixel-is-point tie point into the usual corner-based transform.
  RasterSpec s = utm_spec(wavy);
  s.pixel_is_point = true;
  const std::string pt = write_raster("point.tif", s);
  const std::string area = write_raster("area.tif", utm_spec(wavy));
  const Vec2 a{kX0 + 5.0, kY0 + 33.0}, b{kX0 + 1990.0, kY0 + 990.0};
  const auto p = dem_cross_section(pt, a, b, 11.0), q = dem_cross_section(area, a, b, 11.0);
  ASSERT_EQ(p.points.size(), q.points.size());
  for (std::size_t k = 0; k < p.points.size(); ++k)
    EXPECT_EQ(p.points[k].elevation, q.points[k].elevation) << k;
}

namespace {

// Geographic WGS84 raster, 0.001 degree pixels, lon -0.1..1.1, lat 44.4..45.6; the field is
// linear in (lon, lat), so bilinear interpolation is exact and elevations reveal the path.
double lonlat_field(double lon, double lat) { return 100.0 + 200.0 * lon + 1000.0 * (lat - 45.0); }

const std::string& wgs84_tif() {
  static const std::string p = [] {
    RasterSpec s;
    s.width = 1200;
    s.height = 1200;
    const double gt[6] = {-0.1, 0.001, 0.0, 45.6, 0.0, -0.001};
    std::copy(gt, gt + 6, s.gt);
    s.epsg = 4326;
    s.field = lonlat_field;
    return write_raster("wgs84.tif", s);
  }();
  return p;
}

/// Meridian arc length (m) between latitudes phi1 < phi2 (degrees) on WGS84, by composite
/// Simpson quadrature of the meridian radius M = a (1 - e^2) / (1 - e^2 sin^2 phi)^{3/2}.
double meridian_arc(double phi1, double phi2) {
  const double e2 = kWgs84F * (2.0 - kWgs84F);
  auto M = [&](double p) { return kWgs84A * (1 - e2) / std::pow(1 - e2 * std::sin(p) * std::sin(p), 1.5); };
  const int n = 2000;
  const double lo = phi1 * kPi / 180, h = (phi2 - phi1) * kPi / 180 / n;
  double s = M(lo) + M(lo + n * h);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * M(lo + i * h);
  return s * h / 3.0;
}

}  // namespace

TEST(DemProfile, GeographicNorthSouthDegreeIsTheMeridianArc) {
  const Vec2 a{0.5, 44.5}, b{0.5, 45.5};  // lon, lat: 1 degree centred on 45 N
  const auto p = dem_cross_section(wgs84_tif(), a, b, 10.0);
  EXPECT_TRUE(p.geographic);
  EXPECT_NE(p.crs_name.find("EPSG:4326"), std::string::npos) << p.crs_name;
  geod_geodesic g;
  geod_init(&g, kWgs84A, kWgs84F);
  double s12 = 0;
  geod_inverse(&g, 44.5, 0.5, 45.5, 0.5, &s12, nullptr, nullptr);
  const double arc = meridian_arc(44.5, 45.5);
  std::printf("1 degree N-S at 45 N: profile %.6f m, PROJ geod_inverse %.6f m, Simpson arc %.6f m\n",
              p.length, s12, arc);
  EXPECT_NEAR(p.length, s12, 1e-6);
  EXPECT_NEAR(p.length, arc, 0.01);
  EXPECT_NEAR(p.length, 111131.7777, 0.01);  // GeographicLib/geod: 111131.778 m
  ASSERT_EQ(p.points.size(), static_cast<std::size_t>(std::ceil(s12 / 10.0)) + 1);
  // On a meridian the latitude after distance s is known independently; the field reveals it.
  for (std::size_t k = 0; k < p.points.size(); k += 97) {
    double lat = 0, lon = 0;
    geod_direct(&g, 44.5, 0.5, 0.0, p.points[k].distance, &lat, &lon, nullptr);
    EXPECT_NEAR(p.points[k].elevation, lonlat_field(0.5, lat), 1e-6) << k;
  }
  EXPECT_NEAR(p.points.back().elevation, lonlat_field(0.5, 45.5), 1e-9);
}

TEST(DemProfile, GeographicEastWestFollowsTheGeodesicNotTheParallel) {
  const Vec2 a{0.0, 45.0}, b{1.0, 45.0};
  const auto p = dem_cross_section(wgs84_tif(), a, b, 10.0);
  geod_geodesic g;
  geod_init(&g, kWgs84A, kWgs84F);
  geod_geodesicline line;
  geod_inverseline(&line, &g, 45.0, 0.0, 45.0, 1.0, GEOD_LATITUDE | GEOD_LONGITUDE | GEOD_DISTANCE_IN);
  // The parallel is the rhumb line here: length N cos(phi) dlambda, N = a / sqrt(1 - e^2 sin^2).
  const double e2 = kWgs84F * (2.0 - kWgs84F);
  const double parallel = kWgs84A / std::sqrt(1 - e2 * 0.5) * std::cos(kPi / 4) * kPi / 180;
  std::printf("1 degree E-W at 45 N: profile %.6f m, PROJ geodesic %.6f m, parallel (rhumb) %.6f m\n",
              p.length, line.s13, parallel);
  EXPECT_NEAR(p.length, line.s13, 1e-6);
  EXPECT_LT(p.length, parallel - 0.4);  // geodesic is 0.50 m shorter than the parallel
  // Sample positions: on the geodesic, which bulges poleward by ~0.0011 degree mid-way.
  double mid_lat = 0;
  for (std::size_t k = 0; k + 1 < p.points.size(); k += 50) {
    double lat = 0, lon = 0;
    geod_position(&line, p.points[k].distance, &lat, &lon, nullptr);
    EXPECT_NEAR(p.points[k].elevation, lonlat_field(lon, lat), 1e-6) << k;
  }
  geod_position(&line, line.s13 / 2, &mid_lat, nullptr, nullptr);
  const auto& mid = p.points[p.points.size() / 2];
  std::printf("  mid-way latitude %.6f deg; elevation there %.4f m vs %.4f m on the parallel\n",
              mid_lat, mid.elevation, lonlat_field(mid.distance / p.length, 45.0));
  EXPECT_GT(mid_lat, 45.001);
  EXPECT_GT(mid.elevation - lonlat_field(mid.distance / p.length, 45.0), 1.0);  // 1000 m/deg * 0.0011
}

TEST(DemProfile, GeographicLongitudesWrapAcross360) {
  // A raster stored with longitudes 179..181 (0..360 convention) and a path given as -180.9..179.1.
  RasterSpec s;
  s.width = 200;
  s.height = 100;
  const double gt[6] = {179.0, 0.01, 0.0, 10.5, 0.0, -0.01};
  std::copy(gt, gt + 6, s.gt);
  s.epsg = 4326;
  s.field = [](double lon, double lat) { return 10.0 * (lon - 180.0) + 3.0 * lat; };
  const std::string tif = write_raster("antimeridian.tif", s);
  const auto p = dem_cross_section(tif, {179.5, 10.0}, {-179.5, 10.0}, 100.0);
  geod_geodesic g;
  geod_init(&g, kWgs84A, kWgs84F);
  double s12 = 0;
  geod_inverse(&g, 10.0, 179.5, 10.0, -179.5, &s12, nullptr, nullptr);
  EXPECT_NEAR(p.length, s12, 1e-6);
  EXPECT_NEAR(p.points.front().elevation, 10.0 * -0.5 + 30.0, 1e-9);
  EXPECT_NEAR(p.points.back().elevation, 10.0 * 0.5 + 30.0, 1e-9);
}

TEST(DemProfile, ErrorsNameTheProblem) {
  const std::string tif = planar_tif();
  std::string m = message_of([&] { dem_cross_section(tif, {kX0 + 100, kY0 + 100}, {kX0 + 2500, kY0 + 100}, 10.0); });
  EXPECT_NE(m.find("outside the raster"), std::string::npos) << m;
  EXPECT_NE(m.find("distance 1910 m"), std::string::npos) << m;  // first sample beyond x = 502000
  EXPECT_NE(m.find("502010"), std::string::npos) << m;
  EXPECT_NE(m.find("extent x 500000..502000"), std::string::npos) << m;

  RasterSpec s = utm_spec(planar);
  s.has_nodata = true;
  s.is_nodata = [](int i, int j) { return i >= 100 && i < 105 && j >= 40 && j < 60; };
  const std::string holes = write_raster("holes.tif", s);
  m = message_of([&] { dem_cross_section(holes, {kX0 + 100, kY0 + 500}, {kX0 + 1900, kY0 + 500}, 10.0); });
  EXPECT_NE(m.find("NoData"), std::string::npos) << m;
  // x = 501000 is the first sample between the centres of columns 99 and 100 (hole from 100).
  EXPECT_NE(m.find("distance 900 m"), std::string::npos) << m;
  EXPECT_NE(m.find("(501000, 5000500)"), std::string::npos) << m;
  EXPECT_NE(m.find("column 100, row 49"), std::string::npos) << m;
  EXPECT_NE(m.find("value -9999"), std::string::npos) << m;
  // A path that avoids the hole is fine.
  EXPECT_NO_THROW(dem_cross_section(holes, {kX0 + 100, kY0 + 900}, {kX0 + 1900, kY0 + 900}, 10.0));
  // Float32 raster whose NoData value is not a float (pixels hold it rounded to float).
  s.type = GDT_Float32;
  s.nodata = -3.4e38;
  const std::string holes32 = write_raster("holes32.tif", s);
  m = message_of([&] { dem_cross_section(holes32, {kX0 + 100, kY0 + 500}, {kX0 + 1900, kY0 + 500}, 10.0); });
  EXPECT_NE(m.find("NoData"), std::string::npos) << m;
  EXPECT_NE(m.find("distance 900 m"), std::string::npos) << m;

  m = message_of([&] { dem_cross_section((scratch() / "missing.tif").string(), {0, 0}, {1, 1}, 1.0); });
  EXPECT_NE(m.find("missing.tif: no such file"), std::string::npos) << m;
  {
    std::ofstream(scratch() / "not_a_raster.tif") << "hello\n";
  }
  m = message_of([&] { dem_cross_section((scratch() / "not_a_raster.tif").string(), {0, 0}, {1, 1}, 1.0); });
  EXPECT_NE(m.find("not_a_raster.tif: cannot be opened as a raster"), std::string::npos) << m;

  RasterSpec nocrs = utm_spec(planar);
  nocrs.epsg = 0;
  const std::string bare = write_raster("nocrs.tif", nocrs);
  m = message_of([&] { dem_cross_section(bare, {kX0 + 100, kY0 + 100}, {kX0 + 200, kY0 + 100}, 1.0); });
  EXPECT_NE(m.find("no coordinate reference system"), std::string::npos) << m;
  EXPECT_NE(m.find("gdal_edit.py -a_srs"), std::string::npos) << m;

  for (const double bad : {0.0, -5.0, std::nan("")}) {
    m = message_of([&] { dem_cross_section(tif, {kX0 + 100, kY0 + 100}, {kX0 + 200, kY0 + 100}, bad); });
    EXPECT_NE(m.find("step"), std::string::npos) << m;
    EXPECT_NE(m.find("positive"), std::string::npos) << m;
  }
  m = message_of([&] { dem_cross_section(tif, {kX0 + 100, kY0 + 100}, {kX0 + 1100, kY0 + 100}, 1e-5); });
  EXPECT_NE(m.find("at most 1e7 points"), std::string::npos) << m;
  m = message_of([&] { dem_cross_section(tif, {kX0 + 100, kY0 + 100}, {kX0 + 100, kY0 + 100}, 1.0); });
  EXPECT_NE(m.find("coincide"), std::string::npos) << m;
  m = message_of([&] { dem_cross_section(wgs84_tif(), {0.5, 45.0}, {0.5, 95.0}, 1.0); });
  EXPECT_NE(m.find("latitude"), std::string::npos) << m;
}

TEST(DemProfile, CsvRowsReadBackToTheSameNumbers) {
  const auto p = dem_cross_section(write_raster("csv.tif", utm_spec(wavy)), {kX0 + 10.1, kY0 + 20.2},
                                   {kX0 + 1500.3, kY0 + 700.7}, 0.7);
  const std::string path = (scratch() / "profile.csv").string();
  geometry::write_profile_csv(path, p, {"raster: csv.tif", "two\nlines"});
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> comments;
  while (std::getline(in, line) && line.rfind("#", 0) == 0) comments.push_back(line);
  ASSERT_GE(comments.size(), 4u);
  EXPECT_EQ(comments[0], "# raster: csv.tif");
  EXPECT_EQ(comments[1], "# two");
  EXPECT_EQ(comments[2], "# lines");
  EXPECT_EQ(line, "distance,elevation");
  std::size_t k = 0;
  while (std::getline(in, line)) {
    ASSERT_LT(k, p.points.size());
    const std::size_t comma = line.find(',');
    ASSERT_NE(comma, std::string::npos) << line;
    char* end = nullptr;
    EXPECT_EQ(std::strtod(line.c_str(), &end), p.points[k].distance) << line;
    EXPECT_EQ(*end, ',');
    EXPECT_EQ(std::strtod(line.c_str() + comma + 1, &end), p.points[k].elevation) << line;
    EXPECT_EQ(*end, '\0');
    ++k;
  }
  EXPECT_EQ(k, p.points.size());
}

TEST(ProfileCommand, WritesTheCsvAndParsesPointsStrictly) {
  app::ProfileOptions o;
  o.raster = planar_tif();
  o.from = "500100, 5000100";
  o.to = "501100,5000100";
  o.step = 100;
  o.out = (scratch() / "cmd.csv").string();
  o.quiet = true;
  EXPECT_EQ(app::profile_command(o), 0);
  std::ifstream in(o.out);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("# from: 500100,5000100\n"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("# crs: WGS 84 / UTM zone 33N (EPSG:32633)\n"), std::string::npos);
  const std::size_t header = text.str().find("distance,elevation\n");
  ASSERT_NE(header, std::string::npos) << text.str();
  std::istringstream rows(text.str().substr(header + 19));
  double d = 0, z = 0;
  char comma = 0;
  int n = 0;
  while (rows >> d >> comma >> z) {
    EXPECT_NEAR(d, 100.0 * n, 1e-9);
    EXPECT_NEAR(z, planar(kX0 + 100 + d, kY0 + 100), 1e-9);  // 99 at the start, 109 at the end
    ++n;
  }
  EXPECT_EQ(n, 11);

  for (const char* bad : {"", "1", "1,", ",2", "1,2,3", "1;2", "a,b", "1e,2", "inf,2", "nan,1",
                          "0x10,2", "1 2,3"}) {
    const std::string m = message_of([&] { app::parse_point(bad, "--from"); });
    EXPECT_NE(m.find("--from \"" + std::string(bad) + "\": expected x,y"), std::string::npos) << m;
  }
  EXPECT_EQ(app::parse_point(" -1.5e3 ,\t+2 ", "--to").x, -1500.0);
  EXPECT_EQ(app::parse_point(" -1.5e3 ,\t+2 ", "--to").y, 2.0);
  o.step = -1;
  EXPECT_NE(message_of([&] { app::profile_command(o); }).find("--step -1"), std::string::npos);
}

// What the user sees: every refusal is one line (the program prints it as one "hpmseis: error:"
// line) that starts with what it is about (the raster, the step, the option) and says what to do.
TEST(DemProfile, EveryErrorIsOneLineSayingWhatToDo) {
  const std::string tif = planar_tif();
  const std::string holes = (scratch() / "holes.tif").string();
  {
    RasterSpec s = utm_spec(planar);
    s.has_nodata = true;
    s.is_nodata = [](int i, int j) { return i >= 100 && i < 105 && j >= 40 && j < 60; };
    write_raster("holes.tif", s);
    RasterSpec nocrs = utm_spec(planar);
    nocrs.epsg = 0;
    write_raster("nocrs.tif", nocrs);
    std::ofstream(scratch() / "not_a_raster.tif") << "hello\n";
  }
  struct Case {
    std::function<void()> call;
    std::string starts;  ///< the message's subject
    std::string remedy;  ///< what it tells the user to do
  };
  const std::string missing = (scratch() / "missing.tif").string();
  const std::string junk = (scratch() / "not_a_raster.tif").string();
  const std::string bare = (scratch() / "nocrs.tif").string();
  const std::vector<Case> cases = {
      {[&] { dem_cross_section(tif, {kX0 + 100, kY0 + 100}, {kX0 + 2500, kY0 + 100}, 10.0); },
       tif + ": ", "choose end points whose path stays inside the raster"},
      {[&] { dem_cross_section(missing, {0, 0}, {1, 1}, 1.0); }, missing + ": ", "check the DEM raster's path"},
      {[&] { dem_cross_section(junk, {0, 0}, {1, 1}, 1.0); }, junk + ": ", "check the path and that it is a GeoTIFF"},
      {[&] { dem_cross_section(bare, {kX0 + 100, kY0 + 100}, {kX0 + 200, kY0 + 100}, 1.0); },
       bare + ": ", "assign the DEM's CRS, e.g. gdal_edit.py -a_srs"},
      {[&] { dem_cross_section(holes, {kX0 + 100, kY0 + 500}, {kX0 + 1900, kY0 + 500}, 10.0); },
       holes + ": ", "fill the gaps first (e.g. gdal_fillnodata.py) or choose end points"},
      {[&] { dem_cross_section(tif, {kX0 + 100, kY0 + 100}, {kX0 + 200, kY0 + 100}, 0.0); },
       "profile step 0 m: ", "must be a positive number of metres"},
      {[&] { dem_cross_section(tif, {kX0 + 100, kY0 + 100}, {kX0 + 1100, kY0 + 100}, 1e-5); },
       "profile step 1e-05 m over 1000 m", "use at most 1e7 points (a larger step)"},
      {[&] { dem_cross_section(tif, {kX0 + 100, kY0 + 100}, {kX0 + 100, kY0 + 100}, 1.0); },
       "profile end points (", "give two different points"},
      {[&] { app::parse_point("1;2", "--from"); }, "--from \"1;2\": ", "e.g. --from 500000,5000000"},
  };
  for (const Case& c : cases) {
    const std::string m = message_of(c.call);
    EXPECT_EQ(m.find('\n'), std::string::npos) << "more than one line: " << m;
    EXPECT_EQ(m.rfind(c.starts, 0), 0u) << "does not start with '" << c.starts << "': " << m;
    EXPECT_NE(m.find(c.remedy), std::string::npos) << "does not say '" << c.remedy << "': " << m;
  }
}
