#pragma once
// Stage 2 for the FEM reference: a quadrilateral mesh of the same domain the particles fill,
// generated with the gmsh C++ API (gmsh 4.8). Box and profile domains (with their layer
// interfaces) become structured transfinite patches, one per layer, whose curves follow the
// free surface and the interfaces; gmsh models (.geo) are meshed from their own geometry with
// recombination into quadrilaterals. The free surface needs no tagging: it is simply the edge
// of the mesh.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/domain.hpp"

namespace hpmseis::mesher {

struct QuadMesh {
  std::vector<double> x, y;           ///< node positions (m)
  std::vector<std::int32_t> quads;    ///< 4 node indices per element, counter-clockwise
  std::vector<std::int32_t> material; ///< per element: index into MeshOptions::materials
  std::string description;            ///< one line for banners, e.g. "structured transfinite, 3 layer(s), 760 x 400 elements"
  bool structured = false;            ///< every patch transfinite

  std::size_t n_nodes() const { return x.size(); }
  std::size_t n_elements() const { return material.size(); }
};

struct MeshQuality {
  double min_edge = 0.0, max_edge = 0.0;  ///< m
  double min_angle = 0.0, max_angle = 0.0;  ///< interior corner angles (degrees)
  double max_aspect = 0.0;                ///< longest / shortest edge of one element
  double area = 0.0;                      ///< sum of element areas (m^2)
};

struct MeshOptions {
  double element_size = 0.0;               ///< target edge length (m)
  std::vector<std::string> materials;      ///< the scene's material names (index = material id)
  std::string gmsh_file;                   ///< type = "gmsh": the .geo / .msh the domain came from
};

/// Meshes `domain` with quadrilaterals of about `element_size`. Materials: the first scene
/// material unless a region or interface claims the element (Domain::material_at at the element
/// centre; elements never straddle an interface). gmsh is initialised and finalised inside.
/// Throws InputError (naming the file / interface / gmsh entity and what to do) when the domain
/// cannot be meshed with quadrilaterals: a non-positive size, crossing interfaces, a .msh without
/// quadrilaterals, inverted or degenerate elements.
///
/// box / profile: one transfinite patch per layer (bottom, interfaces sorted by height, top),
/// or, where such a patch folds (a near-vertical cliff: its columns fan out from the many nodes
/// on the steep part, at any element size), each layer meshed unstructured like a .geo below,
/// all with N_x = ceil(longest horizon arc length / element_size) elements across and
/// ceil(layer's largest thickness / element_size) up. A horizon with at most N_x segments gets a
/// node on every vertex (elements shared out to minimise the longest, so horizontal edges may
/// exceed element_size by a fraction of a segment); a finer one is one polyline with nodes at
/// equal arc-length steps (nodes on the polyline, its vertices between them cut by chords).
/// Interfaces may extend beyond the sides (they are cut there) but must span the width.
/// gmsh: a .geo is meshed with Frontal-Delaunay triangles recombined by blossom (Mesh.Algorithm
/// 6, RecombinationAlgorithm 1; Algorithm 8 crashes in Debian's gmsh 4.8.4) and, if triangles
/// remain, remeshed at twice the size and subdivided into quads; a .msh must hold first-order
/// quads only. Nodes used by no quad are dropped. The output is the same on every run.
/// Do not call while holding a gmsh session of your own (gmsh state is global).
QuadMesh mesh_domain(const geometry::Domain& domain, const MeshOptions& options);

/// Edge lengths, angles and total area of a mesh (for banners and tests).
MeshQuality mesh_quality(const QuadMesh& mesh);

/// Throws InputError unless every element has positive area with all four corners convex
/// (a Q4 element with a reflex corner has a Jacobian that changes sign).
void check_mesh(const QuadMesh& mesh, const std::string& what);

/// The test of check_mesh without the message: false, and a corner of the first bad element in
/// *where, when an element is inverted, degenerate or has a reflex corner.
bool mesh_is_valid(const QuadMesh& mesh, Vec2* where = nullptr);

}  // namespace hpmseis::mesher
