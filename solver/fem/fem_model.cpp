// GCC 12 reports a false -Wmaybe-uninitialized / -Wuninitialized inside Eigen's AVX-512
// reductions (avx512fintrin.h, _mm512_extractf64x4_pd, _mm512_max_pd); the pragma must precede
// every include that may pull in the intrinsics headers.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Dense>
#pragma GCC diagnostic pop

#include "solver/fem/fem_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::solver::fem {
namespace {

// Natural coordinates of the corners, counter-clockwise from (-1, -1).
constexpr double kXi[4] = {-1.0, 1.0, 1.0, -1.0};
constexpr double kEta[4] = {-1.0, -1.0, 1.0, 1.0};

/// One element's precomputed data: stiffness (row-major 8 x 8) and lumped node masses.
struct ElementMatrices {
  std::array<double, 64> k{};
  std::array<double, 4> mass{};
  double det_min = 0.0;  ///< smallest det J over the Gauss points
};

/// K_e = sum_g B^T D B det J w and m_a = sum_g rho N_a det J w, 2 x 2 Gauss (w = 1): exact for
/// the mass of a Q4 (det J is linear in xi and eta).
ElementMatrices element_matrices(const double* ex, const double* ey, const Material& mat) {
  ElementMatrices out;
  const double lam = mat.lambda(), mu = mat.mu();
  const double d11 = lam + 2.0 * mu;
  const double g = 1.0 / std::sqrt(3.0);
  out.det_min = std::numeric_limits<double>::infinity();
  for (int gp = 0; gp < 4; ++gp) {
    const double xi = kXi[gp] * g, eta = kEta[gp] * g;
    double dn_dxi[4], dn_deta[4], n[4];
    for (int a = 0; a < 4; ++a) {
      n[a] = 0.25 * (1.0 + kXi[a] * xi) * (1.0 + kEta[a] * eta);
      dn_dxi[a] = 0.25 * kXi[a] * (1.0 + kEta[a] * eta);
      dn_deta[a] = 0.25 * kEta[a] * (1.0 + kXi[a] * xi);
    }
    double j00 = 0, j01 = 0, j10 = 0, j11 = 0;  // J = [dx/dxi dy/dxi; dx/deta dy/deta]
    for (int a = 0; a < 4; ++a) {
      j00 += dn_dxi[a] * ex[a];
      j01 += dn_dxi[a] * ey[a];
      j10 += dn_deta[a] * ex[a];
      j11 += dn_deta[a] * ey[a];
    }
    const double det = j00 * j11 - j01 * j10;
    out.det_min = std::min(out.det_min, det);
    if (!(det > 0.0)) return out;
    double bx[4], by[4];  // dN/dx, dN/dy = J^-1 (dN/dxi, dN/deta)
    for (int a = 0; a < 4; ++a) {
      bx[a] = (j11 * dn_dxi[a] - j01 * dn_deta[a]) / det;
      by[a] = (-j10 * dn_dxi[a] + j00 * dn_deta[a]) / det;
    }
    for (int a = 0; a < 4; ++a) {
      out.mass[static_cast<std::size_t>(a)] += mat.rho * n[a] * det;
      for (int b = 0; b < 4; ++b) {
        // B_a = [bx 0; 0 by; by bx]; B_a^T D B_b. The products are formed so that entry (b, a)
        // rounds exactly as (a, b): K_e is symmetric to the last bit.
        const double kxx = d11 * (bx[a] * bx[b]) + mu * (by[a] * by[b]);
        const double kxy = lam * (bx[a] * by[b]) + mu * (by[a] * bx[b]);
        const double kyx = lam * (by[a] * bx[b]) + mu * (bx[a] * by[b]);
        const double kyy = d11 * (by[a] * by[b]) + mu * (bx[a] * bx[b]);
        const auto r = static_cast<std::size_t>(2 * a), c = static_cast<std::size_t>(2 * b);
        out.k[r * 8 + c] += kxx * det;
        out.k[r * 8 + c + 1] += kxy * det;
        out.k[(r + 1) * 8 + c] += kyx * det;
        out.k[(r + 1) * 8 + c + 1] += kyy * det;
      }
    }
  }
  return out;
}

/// Largest eigenvalue of M_e^-1 K_e (lumped M_e) via the symmetric M^-1/2 K M^-1/2.
double max_eigenvalue(const ElementMatrices& e) {
  Eigen::Matrix<double, 8, 8> a;
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 8; ++c)
      a(r, c) = e.k[static_cast<std::size_t>(r * 8 + c)] /
                std::sqrt(e.mass[static_cast<std::size_t>(r / 2)] *
                          e.mass[static_cast<std::size_t>(c / 2)]);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 8, 8>> solver(a, Eigen::EigenvaluesOnly);
  return solver.eigenvalues().maxCoeff();
}

/// Material and quantised corner offsets relative to corner 0: the identity of an element
/// matrix up to translation. Offsets 6..8 hold the bits of a gridded material's local vp, vs,
/// rho (0 otherwise), so only elements with equal local properties share a matrix.
struct ShapeKey {
  std::int32_t material;
  std::array<std::int64_t, 9> offset;
  bool operator==(const ShapeKey& o) const {
    return material == o.material && offset == o.offset;
  }
};
struct ShapeKeyHash {
  std::size_t operator()(const ShapeKey& k) const {
    std::uint64_t h = 1469598103934665603ull ^ static_cast<std::uint64_t>(k.material);
    for (std::int64_t v : k.offset) {
      h ^= static_cast<std::uint64_t>(v) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
      h *= 1099511628211ull;
    }
    return static_cast<std::size_t>(h);
  }
};

std::string corners_text(const double* ex, const double* ey) {
  std::string s;
  for (int a = 0; a < 4; ++a)
    s += strprintf("%s(%s, %s)", a ? " " : "", num(ex[a]).c_str(), num(ey[a]).c_str());
  return s;
}

}  // namespace

void shape_functions(double xi, double eta, double n[4]) {
  for (int a = 0; a < 4; ++a) n[a] = 0.25 * (1.0 + kXi[a] * xi) * (1.0 + kEta[a] * eta);
}

void shape_gradients(const FemModel& m, std::size_t e, double xi, double eta, double gx[4],
                     double gy[4]) {
  double dxi[4], deta[4];
  double j11 = 0, j12 = 0, j21 = 0, j22 = 0;  // J = d(x, y) / d(xi, eta)
  for (int a = 0; a < 4; ++a) {
    dxi[a] = 0.25 * kXi[a] * (1.0 + kEta[a] * eta);
    deta[a] = 0.25 * (1.0 + kXi[a] * xi) * kEta[a];
    const auto k = static_cast<std::size_t>(m.quads[4 * e + static_cast<std::size_t>(a)]);
    j11 += m.x[k] * dxi[a];
    j12 += m.x[k] * deta[a];
    j21 += m.y[k] * dxi[a];
    j22 += m.y[k] * deta[a];
  }
  const double det = j11 * j22 - j12 * j21;
  for (int a = 0; a < 4; ++a) {
    gx[a] = (j22 * dxi[a] - j21 * deta[a]) / det;
    gy[a] = (-j12 * dxi[a] + j11 * deta[a]) / det;
  }
}

FemModel::FemModel(const mesher::QuadMesh& mesh, const std::vector<Material>& materials,
                   ForceStorage storage)
    : x(mesh.x), y(mesh.y), quads(mesh.quads), material(mesh.material) {
  const std::size_t nn = x.size(), ne = material.size();
  if (y.size() != nn || quads.size() != 4 * ne)
    throw InputError(strprintf("mesh: %zu x and %zu y coordinates, %zu node indices for %zu "
                               "elements (4 expected per element)",
                               nn, y.size(), quads.size(), ne));
  if (ne == 0) throw InputError("mesh: no elements");
  for (std::size_t e = 0; e < ne; ++e) {
    if (material[e] < 0 || static_cast<std::size_t>(material[e]) >= materials.size())
      throw InputError(strprintf("mesh element %zu: material index %d, but %zu materials given",
                                 e, material[e], materials.size()));
    for (std::size_t a = 0; a < 4; ++a)
      if (quads[4 * e + a] < 0 || static_cast<std::size_t>(quads[4 * e + a]) >= nn)
        throw InputError(strprintf("mesh element %zu: node index %d outside [0, %zu)", e,
                                   quads[4 * e + a], nn));
  }

  // Edge lengths: the Courant h and the quantum of the dedupe key.
  min_edge = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t a = 0; a < 4; ++a) {
      const auto i = static_cast<std::size_t>(quads[4 * e + a]);
      const auto j = static_cast<std::size_t>(quads[4 * e + (a + 1) % 4]);
      min_edge = std::min(min_edge, std::hypot(x[j] - x[i], y[j] - y[i]));
    }
  if (!(min_edge > 0.0))
    throw InputError("mesh: an element has an edge of zero length (coincident corners)");
  const double quantum = 1e-9 * min_edge;

  std::unordered_map<ShapeKey, std::int32_t, ShapeKeyHash> unique;
  std::vector<std::array<double, 4>> unique_mass;
  element_matrix.resize(ne);
  std::vector<double> mass(nn, 0.0);
  double lambda_max = 0.0;
  for (std::size_t e = 0; e < ne; ++e) {
    double ex[4], ey[4];
    for (std::size_t a = 0; a < 4; ++a) {
      const auto i = static_cast<std::size_t>(quads[4 * e + a]);
      ex[a] = x[i];
      ey[a] = y[i];
    }
    // A gridded material: its values at the element's centroid, constant over the element.
    const Material mat = materials[static_cast<std::size_t>(material[e])].at(
        0.25 * (ex[0] + ex[1] + ex[2] + ex[3]), 0.25 * (ey[0] + ey[1] + ey[2] + ey[3]));
    ShapeKey key{material[e], {}};
    for (std::size_t a = 1; a < 4; ++a) {
      key.offset[2 * (a - 1)] = std::llround((ex[a] - ex[0]) / quantum);
      key.offset[2 * (a - 1) + 1] = std::llround((ey[a] - ey[0]) / quantum);
    }
    if (materials[static_cast<std::size_t>(material[e])].grid) {
      std::memcpy(&key.offset[6], &mat.vp, sizeof(double));
      std::memcpy(&key.offset[7], &mat.vs, sizeof(double));
      std::memcpy(&key.offset[8], &mat.rho, sizeof(double));
    }
    const auto found = unique.find(key);
    if (found != unique.end()) {
      element_matrix[e] = found->second;
    } else {
      const ElementMatrices m = element_matrices(ex, ey, mat);
      if (!(m.det_min > 0.0))
        throw InputError(strprintf(
            "mesh element %zu has a non-positive Jacobian (det J = %s m^2 at a Gauss point) with "
            "corners %s: it is inverted, degenerate or has a reflex corner; corners must be "
            "counter-clockwise and every interior angle below 180 degrees",
            e, num(m.det_min).c_str(), corners_text(ex, ey).c_str()));
      const auto id = static_cast<std::int32_t>(unique_mass.size());
      unique.emplace(key, id);
      unique_mass.push_back(m.mass);
      matrices.insert(matrices.end(), m.k.begin(), m.k.end());
      lambda_max = std::max(lambda_max, max_eigenvalue(m));
      vp_max = std::max(vp_max, mat.vp);
      element_matrix[e] = id;
    }
    const auto& me = unique_mass[static_cast<std::size_t>(element_matrix[e])];
    for (std::size_t a = 0; a < 4; ++a) mass[static_cast<std::size_t>(quads[4 * e + a])] += me[a];
  }
  omega_max_bound = std::sqrt(lambda_max);

  inv_mass.resize(nn);
  for (std::size_t i = 0; i < nn; ++i) {
    if (!(mass[i] > 0.0))
      throw InputError(strprintf("mesh node %zu at (%s, %s) belongs to no element; remove it",
                                 i, num(x[i]).c_str(), num(y[i]).c_str()));
    inv_mass[i] = 1.0 / mass[i];
  }

  // Node -> element incidence, each node's slots in increasing element order.
  node_begin.assign(nn + 1, 0);
  for (std::int32_t v : quads) ++node_begin[static_cast<std::size_t>(v) + 1];
  for (std::size_t i = 0; i < nn; ++i) node_begin[i + 1] += node_begin[i];
  node_slot.resize(quads.size());
  std::vector<std::int64_t> fill(node_begin.begin(), node_begin.end() - 1);
  for (std::size_t s = 0; s < quads.size(); ++s)
    node_slot[static_cast<std::size_t>(fill[static_cast<std::size_t>(quads[s])]++)] =
        static_cast<std::int32_t>(s);

  const bool assemble =
      storage == ForceStorage::assembled ||
      (storage == ForceStorage::automatic && 4 * n_matrices() > ne);
  if (assemble) assemble_stiffness();
}

void FemModel::assemble_stiffness() {
  // Row i: the distinct nodes of the elements incident to i, ascending; each block summed over
  // those elements in element (CSR slot) order. K_ji is summed over the same elements in the
  // same order as K_ij and K_e is symmetric to the last bit, so K_ji = K_ij^T exactly: only the
  // blocks with j >= i are stored, and a block j < i refers to block (j, i) of row j. Serial
  // and deterministic.
  const std::size_t nn = n_nodes();
  k_begin.assign(nn + 1, 0);
  k_lower_begin.assign(nn + 1, 0);
  k_col.clear();
  k_block.clear();
  k_lower_col.clear();
  k_lower_ref.clear();
  k_col.reserve(5 * nn + 16);  // a structured interior row: 5 stored, 4 referenced blocks
  k_block.reserve(4 * (5 * nn + 16));
  k_lower_col.reserve(4 * nn + 16);
  k_lower_ref.reserve(4 * nn + 16);
  std::vector<std::int32_t> cols;
  std::vector<double> blocks;
  for (std::size_t i = 0; i < nn; ++i) {
    cols.clear();
    for (std::int64_t k = node_begin[i]; k < node_begin[i + 1]; ++k) {
      const auto e = static_cast<std::size_t>(node_slot[static_cast<std::size_t>(k)]) / 4;
      for (std::size_t b = 0; b < 4; ++b) cols.push_back(quads[4 * e + b]);
    }
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    blocks.assign(4 * cols.size(), 0.0);
    for (std::int64_t k = node_begin[i]; k < node_begin[i + 1]; ++k) {
      const auto s = static_cast<std::size_t>(node_slot[static_cast<std::size_t>(k)]);
      const std::size_t e = s / 4, a = s % 4;
      const double* ke = matrices.data() + 64 * static_cast<std::size_t>(element_matrix[e]);
      for (std::size_t b = 0; b < 4; ++b) {
        const auto j = std::lower_bound(cols.begin(), cols.end(), quads[4 * e + b]) - cols.begin();
        double* blk = blocks.data() + 4 * static_cast<std::size_t>(j);
        const double* r0 = ke + 8 * (2 * a) + 2 * b;
        const double* r1 = ke + 8 * (2 * a + 1) + 2 * b;
        blk[0] += r0[0];
        blk[1] += r0[1];
        blk[2] += r1[0];
        blk[3] += r1[1];
      }
    }
    const auto me = static_cast<std::int32_t>(i);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (cols[c] < me) {
        const auto j = static_cast<std::size_t>(cols[c]);
        const auto first = k_col.begin() + k_begin[j], last = k_col.begin() + k_begin[j + 1];
        const auto at = std::lower_bound(first, last, me);
        if (at == last || *at != me)
          throw std::logic_error("fem: assembled stiffness pattern is not symmetric");
        const auto ref = at - k_col.begin();
        if (ref > std::numeric_limits<std::int32_t>::max())
          throw InputError("mesh: too many nodes for the assembled stiffness (2^31 blocks)");
        k_lower_col.push_back(cols[c]);
        k_lower_ref.push_back(static_cast<std::int32_t>(ref));
      } else {
        k_col.push_back(cols[c]);
        k_block.insert(k_block.end(), blocks.begin() + static_cast<std::ptrdiff_t>(4 * c),
                       blocks.begin() + static_cast<std::ptrdiff_t>(4 * c + 4));
      }
    }
    k_begin[i + 1] = static_cast<std::int64_t>(k_col.size());
    k_lower_begin[i + 1] = static_cast<std::int64_t>(k_lower_col.size());
  }
  k_col.shrink_to_fit();
  k_block.shrink_to_fit();
  k_lower_col.shrink_to_fit();
  k_lower_ref.shrink_to_fit();
}

std::size_t FemModel::memory_bytes() const {
  return sizeof(double) * (x.size() + y.size() + inv_mass.size() + matrices.size() +
                           k_block.size()) +
         sizeof(std::int32_t) * (quads.size() + material.size() + element_matrix.size() +
                                 node_slot.size() + k_col.size() + k_lower_col.size() +
                                 k_lower_ref.size()) +
         sizeof(std::int64_t) * (node_begin.size() + k_begin.size() + k_lower_begin.size());
}

namespace {

/// Newton on x(xi, eta) = p for one element; false when it does not settle.
bool inverse_map(const double* ex, const double* ey, double px, double py, double& xi,
                 double& eta) {
  xi = 0.0;
  eta = 0.0;
  for (int it = 0; it < 30; ++it) {
    double n[4];
    shape_functions(xi, eta, n);
    double fx = -px, fy = -py, j00 = 0, j01 = 0, j10 = 0, j11 = 0;
    for (int a = 0; a < 4; ++a) {
      fx += n[a] * ex[a];
      fy += n[a] * ey[a];
      const double dxi = 0.25 * kXi[a] * (1.0 + kEta[a] * eta);
      const double deta = 0.25 * kEta[a] * (1.0 + kXi[a] * xi);
      j00 += dxi * ex[a];
      j01 += dxi * ey[a];
      j10 += deta * ex[a];
      j11 += deta * ey[a];
    }
    // [dx/dxi dx/deta; dy/dxi dy/deta] [dxi; deta] = -[fx; fy]
    const double det = j00 * j11 - j10 * j01;
    if (!(std::fabs(det) > 0.0)) return false;
    const double dxi = -(j11 * fx - j10 * fy) / det;
    const double deta = -(-j01 * fx + j00 * fy) / det;
    xi += dxi;
    eta += deta;
    if (!std::isfinite(xi) || !std::isfinite(eta) || std::fabs(xi) > 10 || std::fabs(eta) > 10)
      return false;
    if (std::fabs(dxi) + std::fabs(deta) < 1e-14) return true;
  }
  return true;
}

}  // namespace

bool locate(const FemModel& model, double px, double py, double tolerance, ElementPoint& out) {
  constexpr double kInside = 1e-10;  // natural-coordinate slack for points on an edge
  double best = std::numeric_limits<double>::infinity();
  ElementPoint nearest;
  for (std::size_t e = 0; e < model.n_elements(); ++e) {
    double ex[4], ey[4];
    double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
    for (std::size_t a = 0; a < 4; ++a) {
      const auto i = static_cast<std::size_t>(model.quads[4 * e + a]);
      ex[a] = model.x[i];
      ey[a] = model.y[i];
      xmin = std::min(xmin, ex[a]);
      xmax = std::max(xmax, ex[a]);
      ymin = std::min(ymin, ey[a]);
      ymax = std::max(ymax, ey[a]);
    }
    // Elements farther than the nearest edge found so far cannot matter (also when p is
    // outside the tolerance: the message names the nearest element and its distance).
    const double reach = best;
    if (px < xmin - reach || px > xmax + reach || py < ymin - reach || py > ymax + reach) continue;
    double xi, eta;
    if (px >= xmin && px <= xmax && py >= ymin && py <= ymax &&
        inverse_map(ex, ey, px, py, xi, eta) && std::fabs(xi) <= 1.0 + kInside &&
        std::fabs(eta) <= 1.0 + kInside) {
      out.element = e;
      out.xi = std::clamp(xi, -1.0, 1.0);
      out.eta = std::clamp(eta, -1.0, 1.0);
      out.distance = 0.0;
      return true;  // the first containing element wins: deterministic
    }
    // Outside this element: the nearest point on its (straight) edges.
    for (std::size_t a = 0; a < 4; ++a) {
      const std::size_t b = (a + 1) % 4;
      const double dx = ex[b] - ex[a], dy = ey[b] - ey[a];
      const double len2 = dx * dx + dy * dy;
      const double s = std::clamp(((px - ex[a]) * dx + (py - ey[a]) * dy) / len2, 0.0, 1.0);
      const double d = std::hypot(ex[a] + s * dx - px, ey[a] + s * dy - py);
      if (d < best) {
        best = d;
        nearest.element = e;
        nearest.xi = kXi[a] + s * (kXi[b] - kXi[a]);
        nearest.eta = kEta[a] + s * (kEta[b] - kEta[a]);
        nearest.distance = d;
      }
    }
  }
  if (!(best <= tolerance)) {
    out = nearest;
    out.distance = best;
    return false;
  }
  out = nearest;
  return true;
}

}  // namespace hpmseis::solver::fem
