#pragma once
// The Q4 finite-element reference (plane strain): bilinear quadrilaterals, 2 x 2 Gauss
// integration of the stiffness K_e = sum_g B_g^T D B_g det(J_g) w_g, row-sum lumped mass
// m_a = sum_b M_ab = int rho N_a dA. Element matrices are precomputed once; elements that are
// translated copies of each other with the same material share one matrix, so a structured mesh
// stores a handful of matrices instead of one per element.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesher/quad_mesh.hpp"
#include "solver/common/material.hpp"

namespace hpmseis::solver::fem {

class FemModel {
 public:
  /// Precomputes element matrices and masses. Throws InputError for an element with a
  /// non-positive Jacobian at a Gauss point (naming the element and its corners). Elements are
  /// deduplicated by material and corner offsets relative to corner 0, quantised to 1e-9 of the
  /// mesh's shortest edge.
  FemModel(const mesher::QuadMesh& mesh, const std::vector<Material>& materials);

  std::size_t n_nodes() const { return x.size(); }
  std::size_t n_elements() const { return element_matrix.size(); }

  std::vector<double> x, y;               ///< node positions (m)
  std::vector<std::int32_t> quads;        ///< 4 nodes per element, counter-clockwise
  std::vector<std::int32_t> material;     ///< per element
  std::vector<double> inv_mass;           ///< 1 / lumped node mass (1/kg per m thickness)
  /// Per element: index into `matrices` of its 8 x 8 stiffness (dofs ux0 uy0 ux1 uy1 ...).
  std::vector<std::int32_t> element_matrix;
  std::vector<double> matrices;           ///< 64 values per unique matrix, row-major (N/m)
  // Node -> element incidence (CSR) for the deterministic gather of element forces.
  std::vector<std::int64_t> node_begin;   ///< size n_nodes + 1
  std::vector<std::int32_t> node_slot;    ///< 4 * element + local node, in element order

  /// Upper bound of omega_max of M^-1 K: max over elements of the largest eigenvalue of
  /// M_e^-1 K_e with the element's own lumped masses (rad/s).
  double omega_max_bound = 0.0;
  double vp_max = 0.0;      ///< m/s
  double min_edge = 0.0;    ///< shortest element edge (m), the h of the Courant number
  std::size_t memory_bytes() const;
};

/// Finds the element containing p (with its natural coordinates xi, eta in [-1, 1]; the first
/// in element order when p lies on a shared edge); a point within `tolerance` (m) outside the
/// mesh is projected onto the nearest element edge. Returns false when p is farther away, with
/// `out` then naming the nearest element and its distance (for messages). Brute force over the
/// elements with a bounding-box prefilter: meant for a few points.
struct ElementPoint {
  std::size_t element = 0;
  double xi = 0.0, eta = 0.0;
  double distance = 0.0;  ///< m from p to the mesh (0 inside)
};
bool locate(const FemModel& model, double px, double py, double tolerance, ElementPoint& out);

/// The four bilinear shape functions N_a(xi, eta), a = 0..3 counter-clockwise from (-1, -1).
void shape_functions(double xi, double eta, double n[4]);

}  // namespace hpmseis::solver::fem
