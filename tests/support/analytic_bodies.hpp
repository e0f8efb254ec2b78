// Bodies with an analytic inside test, for the randomized cases: a sphere, a
// torus, an airfoil section and a thin plate, each triangulated and placed
// (rotated, translated), with a signed distance to the analytic shape and a
// bound on how far the triangles stray from it.
#pragma once
#include <array>
#include <string>

#include "geometry/surface.hpp"

namespace immerse::test {

enum class BodyKind { Sphere, Torus, Airfoil, Plate };
const char* body_kind_name(BodyKind k);
bool parse_body_kind(const std::string& s, BodyKind* k);

struct BodySpec {
  BodyKind kind = BodyKind::Sphere;
  std::array<double, 3> centre{};
  std::array<double, 4> rotation{1, 0, 0, 0};  // quaternion (w, x, y, z), normalised when used
  // Sphere: radius. Torus: major, minor radius. Airfoil: chord, span,
  // thickness ratio. Plate: half-lengths along x, y, z (z thin).
  std::array<double, 3> size{};
  int resolution = 1;  // sphere subdivisions, torus segments around, airfoil stations
  int level = 1;
};

struct AnalyticBody {
  BodySpec spec;
  Surface surface;  // placed
  // The triangles lie within `err` of the analytic surface (measured along
  // the distance sdf() reports).
  double err = 0;
  // Signed, negative inside. A true distance for the sphere, torus and plate;
  // for the airfoil a proxy (the smallest of the distances to the caps, the
  // leading and trailing edge planes and, vertically, to the skin) that is
  // positive exactly outside and exceeds `err` only away from the surface.
  double sdf(const double p[3]) const;
  bool exact_distance() const { return spec.kind != BodyKind::Airfoil; }
};

AnalyticBody make_body(const BodySpec& s);

// world = R(q) * local; R^T maps back.
std::array<double, 9> rotation_matrix(const std::array<double, 4>& q);

}  // namespace immerse::test
