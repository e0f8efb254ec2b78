// An independent checker of a refined mesh: written with std::map and
// straightforward loops, sharing only the shape tables (the CGNS
// conventions) with the code it checks. Returns one message per violation.
#pragma once
#include <string>
#include <vector>

#include "refine/interfaces.hpp"

namespace immerse::test {

struct CheckOptions {
  bool require_balance = true;   // every interface joins levels l and l+1
  double tolerance = 1e-10;      // relative, for closure and positions
};

// Every face is conforming (two cells of equal level), a boundary face, or a
// master/slave of exactly one interface; interface node lists follow the
// paper's numbering with hanging nodes at the formulas' positions; every cell
// is closed (face-area vectors, with hanging sub-faces, sum to zero) and has
// a positive volume.
std::vector<std::string> check_mesh(const Mesh& m, const Interfaces& ifs, CheckOptions o = {});

// Sum of |area vector| of the boundary faces, per tag.
std::vector<std::pair<int, double>> boundary_area_by_tag(const Mesh& m);

double total_volume(const Mesh& m);

}  // namespace immerse::test
