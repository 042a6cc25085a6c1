#pragma once
// The Q4 finite-element reference (plane strain): bilinear quadrilaterals, 2 x 2 Gauss
// integration of the stiffness K_e = sum_g B_g^T D B_g det(J_g) w_g, row-sum lumped mass
// m_a = sum_b M_ab = int rho N_a dA. Element matrices are precomputed once; elements that are
// translated copies of each other with the same material share one matrix, so a structured mesh
// stores a handful of matrices instead of one per element.
//
// The internal force f = K u is applied in one of two ways (ForceStorage):
//  - element: f_e = K_e u_e per element from the shared 8 x 8 matrices into a per-element force
//    buffer, then gathered per node. Fast when the distinct matrices stay in cache (structured
//    meshes, ~1e8 element-steps/s on 2 cores): per element step it streams ~170 B (corners
//    16 B, matrix index 4 B, force buffer written and read 2 x 64 B, incidence 16 B) plus the
//    node arrays. With one matrix per element it would also stream 512 B of matrix per element
//    step and is memory bound (~2.5e7 element-steps/s on a transfinite topography mesh).
//  - assembled (chosen when more than a quarter of the elements have their own matrix): the
//    global K is assembled once in 2 x 2 node blocks, block CSR with rows in node order and
//    columns ascending, each block summed over the incident elements in element order. Since
//    K_ji = K_ij^T to the last bit, only the blocks j >= i are stored (an interior node of a
//    structured-topology mesh: 5 blocks x (32 B values + 4 B column)); a block j < i is read
//    as the transpose of block (j, i) of row j through a column and a position (4 x 8 B, the
//    row j was streamed shortly before, so it is mostly in cache). One step streams ~230 B per
//    node of K (plus the node arrays) and no force buffer, about half the element path's
//    bytes; measured ~1.5-2x faster on samples/paper_fig7. (K u)_i is summed over j ascending
//    in a fixed order per row, so results are bitwise identical for any thread count; they
//    differ from the element path by round-off only (element contributions are summed into K
//    before, not after, the product). Memory: the assembled K adds ~250 B per node; the element
//    matrices are kept (stability bound, inspection, tests), so memory_bytes() grows.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesher/quad_mesh.hpp"
#include "solver/common/material.hpp"

namespace hpmseis::solver::fem {

/// How FemSimulation applies K (see above). `automatic` assembles when more than a quarter of
/// the elements have their own matrix.
enum class ForceStorage { automatic, element, assembled };

class FemModel {
 public:
  /// Precomputes element matrices and masses. Throws InputError for an element with a
  /// non-positive Jacobian at a Gauss point (naming the element and its corners). Elements are
  /// deduplicated by material and corner offsets relative to corner 0, quantised to 1e-9 of the
  /// mesh's shortest edge.
  FemModel(const mesher::QuadMesh& mesh, const std::vector<Material>& materials,
           ForceStorage storage = ForceStorage::automatic);

  std::size_t n_nodes() const { return x.size(); }
  std::size_t n_elements() const { return element_matrix.size(); }
  std::size_t n_matrices() const { return matrices.size() / 64; }
  /// True when FemSimulation uses the assembled block-CSR K (the k_* arrays are then filled).
  bool assembled() const { return !k_begin.empty(); }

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
  // Assembled K (ForceStorage::assembled only; all empty otherwise), symmetric storage. Row i
  // couples node i to the nodes j sharing an element with it. Blocks with j >= i are stored
  // (k_begin / k_col / k_block, j ascending, the diagonal first); a block with j < i is
  // K_ij = K_ji^T, referenced by its position in row j (k_lower_*, j ascending). A row is applied
  // lower part first, so every row sums over j in ascending order.
  std::vector<std::int64_t> k_begin;        ///< size n_nodes + 1 (empty: element path)
  std::vector<std::int32_t> k_col;          ///< node j >= i of each stored block
  std::vector<double> k_block;              ///< 4 per stored block: K_xx K_xy K_yx K_yy (N/m)
  std::vector<std::int64_t> k_lower_begin;  ///< size n_nodes + 1
  std::vector<std::int32_t> k_lower_col;    ///< node j < i
  std::vector<std::int32_t> k_lower_ref;    ///< index of block (j, i) in k_col / k_block

  /// Upper bound of omega_max of M^-1 K: max over elements of the largest eigenvalue of
  /// M_e^-1 K_e with the element's own lumped masses (rad/s).
  double omega_max_bound = 0.0;
  double vp_max = 0.0;      ///< m/s
  double min_edge = 0.0;    ///< shortest element edge (m), the h of the Courant number
  std::size_t memory_bytes() const;

 private:
  void assemble_stiffness();  ///< fills k_begin, k_col, k_block from the element matrices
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

/// Their gradients dN_a/dx, dN_a/dy (1/m) at (xi, eta) of element e: J^-T dN_a/d(xi, eta).
void shape_gradients(const FemModel& model, std::size_t e, double xi, double eta, double gx[4],
                     double gy[4]);

}  // namespace hpmseis::solver::fem
