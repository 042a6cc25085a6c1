#pragma once
// Checks of a Domain with CGAL: every ring simple and consistently oriented (outer
// counter-clockwise, holes clockwise), holes inside the outer ring and no two rings crossing,
// material regions that do not overlap and cover the solid, interfaces that do not cross the
// free surface. Each failure is one InputError naming the origin (file:line or gmsh entity).
#include "geometry/domain.hpp"

namespace hpmseis::geometry {

void validate(const Domain& d);

/// A self-intersection of one ring: the first pair of crossing edges e1 < e2 (edge k joins
/// vertices k and k + 1; neighbours may share only their common vertex), if any.
bool find_crossing(const Ring& r, std::size_t& e1, std::size_t& e2);

}  // namespace hpmseis::geometry
