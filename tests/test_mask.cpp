// Inside/outside and distance against analytic shapes: the winding number on
// clean and damaged surfaces, and the mask and distance on refined meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/closed_surface.hpp"
#include "geometry/mask.hpp"
#include "geometry/winding_number.hpp"
#include "io/mesh_input.hpp"
#include "mesh/measures.hpp"
#include "refine/pipeline.hpp"
#include "support/fixtures.hpp"

using namespace immerse;

namespace {

// Signed distance to the analytic torus about z through the origin.
double torus_sdf(const double p[3], double R, double r) {
  const double q = std::hypot(p[0], p[1]) - R;
  return std::hypot(q, p[2]) - r;
}

// Random points in [-h, h]^3 farther than `margin` from the analytic
// surface: the classification must match everywhere.
template <class Sdf>
int misclassified(const WindingNumber& w, Sdf sdf, double h, double margin, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-h, h);
  int bad = 0, tested = 0;
  while (tested < n) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    const double d = sdf(p);
    if (std::fabs(d) < margin) continue;
    ++tested;
    bad += w.inside(p) != (d < 0);
  }
  return bad;
}

Surface remove_strip(const Surface& s, std::size_t first, std::size_t count) {
  Surface out = s;
  out.tri.erase(out.tri.begin() + 9 * first, out.tri.begin() + 9 * (first + count));
  return out;
}

}  // namespace

TEST(WindingNumber, SphereAndTorusExactAwayFromTheSurface) {
  const Surface sphere = test::sphere_surface(0, 0, 0, 1, 4);
  const WindingNumber ws(sphere);
  auto sphere_sdf = [](const double p[3]) { return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - 1; };
  EXPECT_EQ(misclassified(ws, sphere_sdf, 1.6, 0.01, 20000, 1), 0);
  const Surface torus = test::torus_surface(0, 0, 0, 1, 0.35, 96, 48);
  const WindingNumber wt(torus);
  auto tsdf = [](const double p[3]) { return torus_sdf(p, 1, 0.35); };
  EXPECT_EQ(misclassified(wt, tsdf, 1.5, 0.01, 20000, 2), 0);
  // The far-field expansion costs a few hundredths of w, far from the 1/2
  // threshold; the exact sum (accuracy -> infinity) has none.
  const double centre_of_tube[3] = {1, 0, 0}, hole[3] = {0, 0, 0};
  EXPECT_NEAR(wt(centre_of_tube), 1, 0.05);
  EXPECT_NEAR(wt(hole), 0, 0.05);
  const WindingNumber exact(torus, 1e9);
  EXPECT_NEAR(exact(centre_of_tube), 1, 1e-9);
  EXPECT_NEAR(exact(hole), 0, 1e-9);
}

TEST(WindingNumber, AirfoilSectionExactAwayFromTheSurface) {
  const double t = 0.12, chord = 1, y0 = 0, y1 = 0.2;
  const Surface s = test::naca_surface(t, chord, 120, y0, y1);
  const WindingNumber w(s);
  // The surface must be closed and outward: its enclosed volume is the
  // section's area times the span (positive).
  double vol = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double* a = s.tri.data() + 9 * i;
    vol += (a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) + a[2] * (a[3] * a[7] - a[4] * a[6])) / 6;
  }
  EXPECT_NEAR(vol, 0.2 * 0.685 * t * chord, 0.01 * vol);  // NACA 00tt area = 0.685 t c^2
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> ux(-0.2, 1.2), uy(-0.1, 0.3), uz(-0.15, 0.15);
  int tested = 0, bad = 0;
  while (tested < 20000) {
    const double p[3] = {ux(rng), uy(rng), uz(rng)};
    const double h = test::naca_half_thickness(t, chord, p[0]);
    const bool in_span = p[1] > y0 && p[1] < y1, in_chord = p[0] > 0 && p[0] < chord;
    // Away from the surface: the skins, the caps, the leading and trailing edges.
    if (std::fabs(std::fabs(p[2]) - h) < 0.005 || std::fabs(p[1] - y0) < 0.005 || std::fabs(p[1] - y1) < 0.005 ||
        std::fabs(p[0]) < 0.01 || std::fabs(p[0] - chord) < 0.01)
      continue;
    ++tested;
    bad += w.inside(p) != (in_span && in_chord && std::fabs(p[2]) < h);
  }
  EXPECT_EQ(bad, 0);
}

TEST(WindingNumber, DamagedTorusStillGivesThePersonsAnswer) {
  const Surface torus = test::torus_surface(0, 0, 0, 1, 0.35, 96, 48);
  auto tsdf = [](const double p[3]) { return torus_sdf(p, 1, 0.35); };
  // A strip of triangles removed (one row of quads around the tube).
  const Surface holed = remove_strip(torus, 2 * 48 * 10, 2 * 48);
  ASSERT_EQ(holed.size(), torus.size() - 96);
  EXPECT_EQ(misclassified(WindingNumber(holed), tsdf, 1.5, 0.1, 20000, 3), 0);
  // Flipped and duplicated triangles: flip one in ten (and keep a correctly
  // oriented duplicate of each), duplicate one in seven.
  Surface messy;
  for (std::size_t i = 0; i < torus.size(); ++i) {
    const double* t = torus.tri.data() + 9 * i;
    messy.tri.insert(messy.tri.end(), t, t + 9);
    if (i % 7 == 0) messy.tri.insert(messy.tri.end(), t, t + 9);
    if (i % 10 == 0) {  // a flipped copy cancels one of the two
      const double f[9] = {t[0], t[1], t[2], t[6], t[7], t[8], t[3], t[4], t[5]};
      messy.tri.insert(messy.tri.end(), f, f + 9);
      messy.tri.insert(messy.tri.end(), t, t + 9);
    }
  }
  EXPECT_EQ(misclassified(WindingNumber(messy), tsdf, 1.5, 0.01, 20000, 4), 0);
}

TEST(WindingNumber, QueriesOnVerticesAndEdges) {
  // A cube of 12 triangles: queries exactly on its vertices, edges and faces
  // give finite numbers, and points just off them the right side.
  Surface cube;
  const double v[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  for (const auto& t : f)
    for (int k : t) cube.tri.insert(cube.tri.end(), v[k], v[k] + 3);
  const WindingNumber w(cube);
  for (const auto& p : v) EXPECT_TRUE(std::isfinite(w(p)));
  const double edge_mid[3] = {0.5, 0, 0}, diagonal_mid[3] = {0.5, 0.5, 0};
  EXPECT_TRUE(std::isfinite(w(edge_mid)));
  EXPECT_TRUE(std::isfinite(w(diagonal_mid)));
  // Just inside and outside a vertex, an edge and a face diagonal (where two
  // triangles meet): the cases that trip a single ray.
  const double eps = 1e-9;
  const double in_v[3] = {eps, eps, eps}, out_v[3] = {-eps, -eps, -eps};
  const double in_e[3] = {0.5, eps, eps}, out_e[3] = {0.5, -eps, -eps};
  const double in_d[3] = {0.5, 0.5, eps}, out_d[3] = {0.5, 0.5, -eps};
  EXPECT_TRUE(w.inside(in_v));
  EXPECT_FALSE(w.inside(out_v));
  EXPECT_TRUE(w.inside(in_e));
  EXPECT_FALSE(w.inside(out_e));
  EXPECT_TRUE(w.inside(in_d));
  EXPECT_FALSE(w.inside(out_d));
}

namespace {

struct Refined {
  RefineResult r;
  Mask mask;
};

// The hybrid channel refined around a sphere, with the mask and distance.
Refined sphere_case(int level, BodyIndex& idx, const WindingNumber& w) {
  Mesh m = test::hybrid_mesh();
  const std::vector<BodyTarget> bodies{{"sphere", &idx, level}};
  Refined out{refine(std::move(m), bodies, {}), {}};
  const std::vector<BodyQueries> q{{&idx, &w}};
  out.mask = compute_mask(out.r.mesh, out.r.interfaces, q, {});
  return out;
}

// The level-3 sphere case with the body known closed (its mask's queries
// told so), for the tests of the closed-surface shortcuts.
struct ClosedSphere {
  Surface s = test::sphere_surface(2.0, 0.5, 0.5, 0.3, 4);
  BodyIndex idx{s};
  WindingNumber w{s};
  Refined k = sphere_case(3, idx, w);
  std::vector<BodyQueries> q{{&idx, &w, true}};
};

}  // namespace

TEST(Mask, RefinedMeshAgainstTheAnalyticSphere) {
  const double c[3] = {2.0, 0.5, 0.5}, R = 0.3;
  const Surface s = test::sphere_surface(c[0], c[1], c[2], R, 4);
  BodyIndex idx(s);
  const WindingNumber w(s);
  const Refined k = sphere_case(3, idx, w);
  const Mesh& m = k.r.mesh;
  ASSERT_EQ(k.mask.cell_inside.size(), std::size_t(m.num_cells()));
  EXPECT_GT(k.mask.regions, 1);  // inside and outside at least
  auto sdf = [&](const double* p) { return std::sqrt(std::pow(p[0] - c[0], 2) + std::pow(p[1] - c[1], 2) + std::pow(p[2] - c[2], 2)) - R; };
  // Icosphere with 4 subdivisions: the chord error is below 0.5% of R.
  const double tri_err = 0.005 * R;
  Index cells_checked = 0, inside = 0;
  std::vector<double> node_h(m.num_nodes(), 0);
  for (Index cc = 0; cc < m.num_cells(); ++cc) {
    const double h = cell_size(m, cc);
    for (Index n : m.cell_nodes(cc)) node_h[n] = std::max(node_h[n], h);
    const Vec3 p = cell_centroid(m, cc);
    const double d = sdf(p.data());
    EXPECT_NEAR(k.mask.cell_distance[cc], d, tri_err + 1e-12) << cc;
    if (std::fabs(d) <= h) continue;
    ++cells_checked;
    inside += d < 0;
    ASSERT_EQ(k.mask.cell_inside[cc], d < 0) << "cell " << cc;
    ASSERT_EQ(k.mask.cell_body[cc], d < 0 ? 0 : -1);
  }
  EXPECT_GT(inside, 100);
  EXPECT_GT(cells_checked, m.num_cells() / 2);
  for (Index n = 0; n < m.num_nodes(); ++n) {
    const double d = sdf(m.point(n));
    EXPECT_NEAR(k.mask.node_distance[n], d, tri_err + 1e-12) << n;
    if (std::fabs(d) > node_h[n]) ASSERT_EQ(k.mask.node_inside[n], d < 0) << "node " << n;
  }
  // Only a fraction of the points needed a winding number.
  EXPECT_LT(k.mask.winding_queries, (m.num_cells() + m.num_nodes()) / 2);
  // The refinement's adjacency gives the same regions as a face search.
  ASSERT_FALSE(k.r.adjacency.code.empty());
  const std::vector<BodyQueries> q{{&idx, &w}};
  const Mask by_adj = compute_mask(m, k.r.interfaces, q, {}, &k.r.adjacency);
  EXPECT_EQ(by_adj.regions, k.mask.regions);
  EXPECT_EQ(by_adj.cell_body, k.mask.cell_body);
  EXPECT_EQ(by_adj.node_body, k.mask.node_body);
}

TEST(Mask, OverlappingBodiesAndABodyOutsideTheDomain) {
  Mesh m = make_cartesian({{0, 0, 0}, {2, 1, 1}, {8, 4, 4}});
  // Two overlapping spheres; the second also sticks out of the box.
  const Surface a = test::sphere_surface(0.8, 0.5, 0.5, 0.3, 3), b = test::sphere_surface(1.1, 0.5, 0.9, 0.3, 3);
  BodyIndex ia(a), ib(b);
  const WindingNumber wa(a), wb(b);
  const std::vector<BodyTarget> bodies{{"a", &ia, 2}, {"b", &ib, 2}};
  const RefineResult r = refine(std::move(m), bodies, {});
  const std::vector<BodyQueries> q{{&ia, &wa}, {&ib, &wb}};
  const Mask mk = compute_mask(r.mesh, r.interfaces, q, {true, 0.25});
  auto dist = [](const double* p, double x, double y, double z) { return std::sqrt(std::pow(p[0] - x, 2) + std::pow(p[1] - y, 2) + std::pow(p[2] - z, 2)) - 0.3; };
  int in_a = 0, in_b_only = 0;
  for (Index c = 0; c < r.mesh.num_cells(); ++c) {
    const Vec3 p = cell_centroid(r.mesh, c);
    const double da = dist(p.data(), 0.8, 0.5, 0.5), db = dist(p.data(), 1.1, 0.5, 0.9);
    const double h = cell_size(r.mesh, c);
    if (std::fabs(da) <= h || std::fabs(db) <= h) continue;
    const int want = da < 0 ? 0 : db < 0 ? 1 : -1;  // the first body that contains it
    ASSERT_EQ(mk.cell_body[c], want) << c;
    in_a += want == 0;
    in_b_only += want == 1;
    // Bounded distance: never beyond the cut-off.
    ASSERT_LE(std::fabs(mk.cell_distance[c]), 0.25);
  }
  EXPECT_GT(in_a, 0);
  EXPECT_GT(in_b_only, 0);
  // Given the surfaces instead of the trees, the mask builds the trees it
  // queries itself (two bodies: every cut cell's points are queried), with
  // the same labels.
  const std::vector<BodyQueries> lazy{{&ia, nullptr, false, &a}, {&ib, nullptr, false, &b}};
  const Mask built = compute_mask(r.mesh, r.interfaces, lazy, {true, 0.25});
  EXPECT_GT(built.winding_queries, 0);
  EXPECT_EQ(built.cell_body, mk.cell_body);
  EXPECT_EQ(built.node_body, mk.node_body);
  EXPECT_EQ(built.cell_distance, mk.cell_distance);
  // Given neither, it takes the triangles from the indexes: the same
  // surfaces, triangle for triangle.
  for (std::int32_t t = 0; t < std::int32_t(a.size()); ++t)
    ASSERT_TRUE(std::equal(a.tri.begin() + 9 * t, a.tri.begin() + 9 * t + 9, ia.triangle(t).begin())) << t;
  const std::vector<BodyQueries> from_index{{&ia, nullptr, false, nullptr}, {&ib, nullptr, false, nullptr}};
  const Mask rebuilt = compute_mask(r.mesh, r.interfaces, from_index, {true, 0.25});
  EXPECT_GT(rebuilt.winding_queries, 0);
  EXPECT_EQ(rebuilt.cell_body, mk.cell_body);
  EXPECT_EQ(rebuilt.node_body, mk.node_body);
}

namespace {

// Refines a Cartesian box around `s` to `level`, computes the mask and
// checks every cell centre and node that `far(p, h)` says is more than a cell
// size h from the surface against `inside(p)`.
template <class Inside, class Far>
Index check_mesh_mask(const Surface& s, const CartesianSpec& box, int level, Inside inside, Far far,
                      double min_checked = 0.25) {
  BodyIndex idx(s);
  const WindingNumber w(s);
  const RefineResult r = refine(make_cartesian(box), std::vector<BodyTarget>{{"b", &idx, level}}, {});
  const std::vector<BodyQueries> q{{&idx, &w}};
  MaskOptions opt;
  opt.distance = false;
  const Mask mk = compute_mask(r.mesh, r.interfaces, q, opt);
  const Mesh& m = r.mesh;
  std::vector<double> node_h(m.num_nodes(), 0);
  Index checked = 0, in = 0, wrong_cells = 0, wrong_nodes = 0;
  for (Index c = 0; c < m.num_cells(); ++c) {
    const double h = cell_size(m, c);
    for (Index n : m.cell_nodes(c)) node_h[n] = std::max(node_h[n], h);
    const Vec3 p = cell_centroid(m, c);
    if (!far(p.data(), h)) continue;
    ++checked;
    in += inside(p.data());
    wrong_cells += mk.cell_inside[c] != inside(p.data());
  }
  for (Index n = 0; n < m.num_nodes(); ++n)
    if (far(m.point(n), node_h[n])) wrong_nodes += mk.node_inside[n] != inside(m.point(n));
  EXPECT_EQ(wrong_cells, 0);
  EXPECT_EQ(wrong_nodes, 0);
  EXPECT_GT(in, 10);
  EXPECT_GT(checked, min_checked * m.num_cells());
  return mk.leaky_cells;
}

}  // namespace

TEST(Mask, RefinedMeshAgainstTheAnalyticTorus) {
  const Surface s = test::torus_surface(0, 0, 0, 1, 0.35, 96, 48);
  const Index leaky = check_mesh_mask(s, {{-1.6, -1.6, -0.6}, {1.6, 1.6, 0.6}, {8, 8, 3}}, 3,
                                      [](const double* p) { return torus_sdf(p, 1, 0.35) < 0; },
                                      [](const double* p, double h) { return std::fabs(torus_sdf(p, 1, 0.35)) > h; });
  EXPECT_EQ(leaky, 0);  // a closed surface: every region is consistent
}

TEST(Mask, RefinedMeshAgainstTheAnalyticAirfoil) {
  const double t = 0.12, y0 = 0.02, y1 = 0.18;
  const Surface s = test::naca_surface(t, 1, 120, y0, y1);
  auto inside = [&](const double* p) {
    return p[0] > 0 && p[0] < 1 && p[1] > y0 && p[1] < y1 && std::fabs(p[2]) < test::naca_half_thickness(t, 1, p[0]);
  };
  auto far = [&](const double* p, double h) {
    const double skin = std::fabs(std::fabs(p[2]) - test::naca_half_thickness(t, 1, p[0]));
    return skin > 2 * h && std::fabs(p[1] - y0) > h && std::fabs(p[1] - y1) > h && std::fabs(p[0]) > 2 * h &&
           std::fabs(p[0] - 1) > 2 * h;
  };
  check_mesh_mask(s, {{-0.25, 0, -0.25}, {1.25, 0.2, 0.25}, {12, 2, 4}}, 4, inside, far, 0.03);
}

TEST(Mask, RefinedMeshAroundADamagedTorus) {
  // A strip of triangles removed: regions of uncut cells leak from inside to
  // outside through the hole, are detected and evaluated cell by cell.
  const Surface torus = test::torus_surface(0, 0, 0, 1, 0.35, 96, 48);
  Surface holed = torus;
  holed.tri.erase(holed.tri.begin() + 9 * 2 * 48 * 10, holed.tri.begin() + 9 * 2 * 48 * 11);
  const Index leaky = check_mesh_mask(
      holed, {{-1.6, -1.6, -0.6}, {1.6, 1.6, 0.6}, {8, 8, 3}}, 3, [](const double* p) { return torus_sdf(p, 1, 0.35) < 0; },
      [](const double* p, double h) { return std::fabs(torus_sdf(p, 1, 0.35)) > std::max(h, 0.05); });
  EXPECT_GT(leaky, 0);  // the hole was found and its region evaluated one by one
}

TEST(Mask, RefinedMeshAroundATorusWithFlippedAndDuplicatedTriangles) {
  const Surface torus = test::torus_surface(0, 0, 0, 1, 0.35, 96, 48);
  Surface messy;
  for (std::size_t i = 0; i < torus.size(); ++i) {
    const double* t = torus.tri.data() + 9 * i;
    messy.tri.insert(messy.tri.end(), t, t + 9);
    if (i % 5 == 0) messy.tri.insert(messy.tri.end(), t, t + 9);  // duplicated
    if (i % 9 == 0) {  // a flipped copy and one more right copy
      const double f[9] = {t[0], t[1], t[2], t[6], t[7], t[8], t[3], t[4], t[5]};
      messy.tri.insert(messy.tri.end(), f, f + 9);
      messy.tri.insert(messy.tri.end(), t, t + 9);
    }
  }
  check_mesh_mask(messy, {{-1.6, -1.6, -0.6}, {1.6, 1.6, 0.6}, {8, 8, 3}}, 3,
                  [](const double* p) { return torus_sdf(p, 1, 0.35) < 0; },
                  [](const double* p, double h) { return std::fabs(torus_sdf(p, 1, 0.35)) > h; });
}

TEST(ClosedSurface, ClosedOrientedSurfacesOnly) {
  const Surface sphere = test::sphere_surface(0, 0, 0, 1, 3);
  EXPECT_TRUE(is_closed(sphere));
  // The test torus closes its seam with cos/sin of 2 pi, which are not
  // exactly those of 0: its vertices there do not join.
  EXPECT_FALSE(is_closed(test::torus_surface(0, 0, 0, 1, 0.35, 96, 48)));
  Surface holed = sphere;  // a triangle removed
  holed.tri.erase(holed.tri.begin() + 9 * 7, holed.tri.begin() + 9 * 8);
  EXPECT_FALSE(is_closed(holed));
  Surface flipped = sphere;  // one triangle turned over
  std::swap_ranges(flipped.tri.begin() + 3, flipped.tri.begin() + 6, flipped.tri.begin() + 6);
  EXPECT_FALSE(is_closed(flipped));
  Surface doubled = sphere;  // a triangle twice
  doubled.tri.insert(doubled.tri.end(), sphere.tri.begin(), sphere.tri.begin() + 9);
  EXPECT_FALSE(is_closed(doubled));
  Surface two = sphere;  // two closed pieces are one closed surface
  for (std::size_t i = 0; i < sphere.tri.size(); ++i) two.tri.push_back(sphere.tri[i] + (i % 3 == 0 ? 3.0 : 0.0));
  EXPECT_TRUE(is_closed(two));
  // -0 and 0 are the same point: writing one for the other in every other
  // triangle closes nothing less.
  Surface signed_zeros = sphere;
  int zeros = 0;
  for (std::size_t i = 0; i < signed_zeros.tri.size(); ++i)
    if (signed_zeros.tri[i] == 0 && (i / 9) % 2 == 0) {
      signed_zeros.tri[i] = std::signbit(signed_zeros.tri[i]) ? 0.0 : -0.0;
      ++zeros;
    }
  ASSERT_GT(zeros, 0);
  EXPECT_TRUE(is_closed(signed_zeros));
  EXPECT_FALSE(is_closed(Surface{}));
  Surface degenerate = sphere;  // a triangle with two equal corners
  std::copy(sphere.tri.begin() + 9 * 5, sphere.tri.begin() + 9 * 5 + 3, degenerate.tri.begin() + 9 * 5 + 3);
  EXPECT_FALSE(is_closed(degenerate));
  // The smallest closed solid: 4 triangles, as many vertices.
  Surface tetra;
  {
    const double v[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (const auto& t : f)
      for (int k : t) tetra.tri.insert(tetra.tri.end(), v[k], v[k] + 3);
  }
  EXPECT_TRUE(is_closed(tetra));
  // A flat pillow, one triangle both ways: closed with 3 vertices for 2
  // triangles, the most a closed surface has (3F / 2, the welding's bound).
  Surface pillow;
  pillow.tri = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 1, 0, 0};
  EXPECT_TRUE(is_closed(pillow));
  // A soup: every triangle moved apart, three vertices each, more than a
  // closed surface has: open.
  Surface soup = sphere;
  for (std::size_t i = 0; i < soup.tri.size(); ++i) soup.tri[i] += double(i / 9) * 4.0;
  EXPECT_FALSE(is_closed(soup));

  // The hash decides only the speed: hashes that many points share (all,
  // by one coordinate's sign, by a coarse grid) give the same answers.
  const std::pair<const Surface*, bool> cases[] = {{&sphere, true},  {&holed, false},       {&flipped, false},
                                                   {&doubled, false}, {&two, true},         {&signed_zeros, true},
                                                   {&degenerate, false}, {&tetra, true},    {&soup, false},
                                                   {&pillow, true}};
  const PointHash hashes[] = {
      [](const double*) -> std::uint64_t { return 0; },
      [](const double* p) -> std::uint64_t { return p[0] > 0 ? ~std::uint64_t(0) : 0; },
      [](const double* p) -> std::uint64_t {
        return std::uint64_t(std::int64_t(std::floor(p[0] * 2)) * 73856093 ^ std::int64_t(std::floor(p[1] * 2)) * 19349663 ^
                             std::int64_t(std::floor(p[2] * 2)) * 83492791);
      }};
  for (const auto& [surface, closed] : cases)
    for (int h = 0; h < 3; ++h) EXPECT_EQ(is_closed_with_hash(*surface, hashes[h]), closed) << "hash " << h;
}

TEST(Mask, ClosedSurfaceGivesTheSameLabelsWithFewerQueries) {
  const ClosedSphere c;
  ASSERT_TRUE(is_closed(c.s));
  const Refined& k = c.k;
  const std::vector<BodyQueries>& q = c.q;
  const Mask fast = compute_mask(k.r.mesh, k.r.interfaces, q, {}, &k.r.adjacency);
  EXPECT_EQ(fast.cell_body, k.mask.cell_body);
  EXPECT_EQ(fast.node_body, k.mask.node_body);
  EXPECT_EQ(fast.cell_distance, k.mask.cell_distance);
  EXPECT_LT(fast.winding_queries, k.mask.winding_queries * 3 / 4);
  EXPECT_EQ(fast.leaky_cells, 0);
  // One closed body: the cut cells' points come from crossings, not queries.
  EXPECT_GT(fast.crossing_points, k.r.mesh.num_cells() / 20);
  EXPECT_LT(fast.winding_queries, 20);
}

// The crossings counted a few cut cells at a time, each block from what the
// blocks before it labelled, give the same labels; and the mask that takes
// the adjacency over gives them too, and leaves it freed.
TEST(Mask, CrossingBlocksAndATakenAdjacencyGiveTheSameLabels) {
  const ClosedSphere c;
  const Refined& k = c.k;
  const std::vector<BodyQueries>& q = c.q;
  const Mask whole = compute_mask(k.r.mesh, k.r.interfaces, q, {}, &k.r.adjacency);
  ASSERT_GT(whole.cut_cells, 100);
  ASSERT_GT(whole.crossing_points, k.r.mesh.num_cells() / 20);
  for (std::size_t block : {1, 7, 64}) {
    MaskOptions opt;
    opt.crossing_block = block;
    const Mask b = compute_mask(k.r.mesh, k.r.interfaces, q, opt, &k.r.adjacency);
    EXPECT_EQ(b.cell_body, whole.cell_body) << block;
    EXPECT_EQ(b.node_body, whole.node_body) << block;
    EXPECT_EQ(b.node_inside, whole.node_inside) << block;
    // Still from the crossings, not from queries.
    EXPECT_GT(b.crossing_points, whole.crossing_points * 9 / 10) << block;
    EXPECT_LT(b.winding_queries, 20) << block;
  }
  Adjacency given = k.r.adjacency;
  const Mask taken = compute_mask(k.r.mesh, k.r.interfaces, q, {}, std::move(given));
  EXPECT_TRUE(given.code.empty());
  EXPECT_EQ(taken.regions, whole.regions);
  EXPECT_EQ(taken.cell_body, whole.cell_body);
  EXPECT_EQ(taken.node_body, whole.node_body);
  EXPECT_EQ(taken.cell_distance, whole.cell_distance);
  EXPECT_EQ(taken.node_distance, whole.node_distance);
}

// After the refinement no cell below the body's level is cut: the mask told
// so (uncut_below) tests only the finest cells and gives the same answer.
TEST(Mask, CellsBelowTheBodyLevelAreKnownUncut) {
  const ClosedSphere c;
  const Refined& k = c.k;
  const std::vector<BodyQueries>& q = c.q;
  MaskOptions all, told;
  told.uncut_below = 3;
  const Mask a = compute_mask(k.r.mesh, k.r.interfaces, q, all, &k.r.adjacency);
  const Mask b = compute_mask(k.r.mesh, k.r.interfaces, q, told, &k.r.adjacency);
  EXPECT_GT(a.cut_cells, 100);
  EXPECT_EQ(b.cut_cells, a.cut_cells);
  EXPECT_EQ(b.cell_body, a.cell_body);
  EXPECT_EQ(b.node_body, a.node_body);
  EXPECT_EQ(b.cell_distance, a.cell_distance);
  EXPECT_EQ(b.node_distance, a.node_distance);
  // Told too much (a level above the body's), it misses the cut cells.
  told.uncut_below = 4;
  EXPECT_EQ(compute_mask(k.r.mesh, k.r.interfaces, q, told, &k.r.adjacency).cut_cells, 0);
}

// Two overlapping spheres in one file: closed (every edge twice, once each
// way), with winding number 2 where they overlap. Counting crossings keeps
// the integer, so the overlap stays inside; on distorted cells (faces not
// planar), the labels equal the winding number's at every point.
TEST(Mask, CrossingsLabelOverlappingPiecesAsTheWindingNumberDoes) {
  Surface s = test::sphere_surface(1.9, 0.5, 0.5, 0.3, 4);
  const Surface b = test::sphere_surface(2.15, 0.55, 0.5, 0.25, 4);
  s.tri.insert(s.tri.end(), b.tri.begin(), b.tri.end());
  ASSERT_TRUE(is_closed(s));
  BodyIndex idx(s);
  const WindingNumber w(s);
  Mesh mesh = test::hybrid_mesh();
  test::distort_interior(mesh, 0.2, 3);
  const RefineResult r = refine(std::move(mesh), std::vector<BodyTarget>{{"two", &idx, 3}}, {});
  MaskOptions opt;
  opt.distance = false;
  const std::vector<BodyQueries> open{{&idx, &w, false}}, closed{{&idx, &w, true}};
  const Mask queried = compute_mask(r.mesh, r.interfaces, open, opt, &r.adjacency);
  const Mask crossed = compute_mask(r.mesh, r.interfaces, closed, opt, &r.adjacency);
  EXPECT_GT(crossed.crossing_points, r.mesh.num_cells() / 20);
  EXPECT_EQ(crossed.cell_body, queried.cell_body);
  EXPECT_EQ(crossed.node_body, queried.node_body);
  // And the overlap is inside: points inside both spheres.
  Index in_both = 0;
  for (Index c = 0; c < r.mesh.num_cells(); ++c) {
    const Vec3 p = cell_centroid(r.mesh, c);
    const double da = std::hypot(p[0] - 1.9, p[1] - 0.5, p[2] - 0.5), db = std::hypot(p[0] - 2.15, p[1] - 0.55, p[2] - 0.5);
    if (da < 0.28 && db < 0.23) {
      ++in_both;
      EXPECT_EQ(crossed.cell_body[c], 0) << c;
    }
  }
  EXPECT_GT(in_both, 10);
}

// A body whose faces lie on the mesh's planes: segments between mesh points
// run along its faces and through its edges and corners, and nodes lie on
// it. Every point is still labelled by counting crossings (detours round the
// degenerate segments), no winding tree is built, and the nodes on the
// surface are inside (the closed body).
TEST(Mask, BodyOnTheMeshPlanesNeedsNoWindingQuery) {
  Surface cube;
  const double lo = 0.25, hi = 0.75;
  const double v[8][3] = {{lo, lo, lo}, {hi, lo, lo}, {hi, hi, lo}, {lo, hi, lo},
                          {lo, lo, hi}, {hi, lo, hi}, {hi, hi, hi}, {lo, hi, hi}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  for (const auto& t : f)
    for (int k : t) cube.tri.insert(cube.tri.end(), v[k], v[k] + 3);
  ASSERT_TRUE(is_closed(cube));
  BodyIndex idx(cube);
  const RefineResult r = refine(make_cartesian({{0, 0, 0}, {1, 1, 1}, {8, 8, 8}}),
                                std::vector<BodyTarget>{{"cube", &idx, 2}}, {});
  const std::vector<BodyQueries> q{{&idx, nullptr, true, &cube}};
  const Mask mk = compute_mask(r.mesh, r.interfaces, q, {}, &r.adjacency);
  EXPECT_EQ(mk.winding_queries, 0);
  EXPECT_GT(mk.cut_cells, 100);
  const Mesh& m = r.mesh;
  auto in_closed = [&](const double* p) {
    for (int d = 0; d < 3; ++d)
      if (p[d] < lo || p[d] > hi) return false;
    return true;
  };
  Index on_surface = 0;
  for (Index c = 0; c < m.num_cells(); ++c) {
    const Vec3 p = cell_centroid(m, c);
    ASSERT_EQ(mk.cell_inside[c], in_closed(p.data())) << "cell " << c;
  }
  for (Index n = 0; n < m.num_nodes(); ++n) {
    const double* p = m.point(n);
    ASSERT_EQ(mk.node_inside[n], in_closed(p)) << "node " << n;
    on_surface += in_closed(p) && (p[0] == lo || p[0] == hi || p[1] == lo || p[1] == hi || p[2] == lo || p[2] == hi);
    ASSERT_EQ(mk.node_distance[n] <= 0, in_closed(p)) << "node " << n;
  }
  EXPECT_GT(on_surface, 500);
}

namespace {

// The refinement's cut tests (BodyTarget::cut_for_mask) against the
// index's own, cell by cell and body by body, and the mask made with them
// against the mask made without: on the hybrid channel (distorted cells:
// the tetrahedra test) and on a box of hexahedra (axis-aligned boxes).
// Bodies whose cut_of is false are not tested by the refinement (as one
// refined around several positions): their body_cut stays empty.
void expect_refinement_cuts_are_the_masks(Mesh background, const std::vector<const Surface*>& surfaces,
                                          const std::vector<int>& levels, std::vector<bool> cut_of = {}) {
  cut_of.resize(surfaces.size(), true);
  std::vector<BodyIndex> idx;
  std::vector<WindingNumber> w;
  std::vector<BodyTarget> bodies;
  for (const Surface* s : surfaces) {
    idx.emplace_back(*s);
    w.emplace_back(*s);
  }
  for (std::size_t i = 0; i < surfaces.size(); ++i) bodies.push_back({"body", &idx[i], levels[i]});
  std::vector<BodyTarget> cut = bodies;
  for (std::size_t i = 0; i < cut.size(); ++i) cut[i].cut_for_mask = cut_of[i];
  const RefineResult a = refine(background, cut, {});
  const RefineResult b = refine(std::move(background), bodies, {});
  ASSERT_EQ(a.mesh.num_cells(), b.mesh.num_cells());
  ASSERT_EQ(a.mesh.nodes, b.mesh.nodes);
  ASSERT_EQ(a.body_cut.size(), surfaces.size());
  EXPECT_TRUE(b.body_cut.empty());
  std::vector<BodyQueries> told, own;
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    own.push_back({&idx[i], &w[i], true});
    if (!cut_of[i]) {
      EXPECT_TRUE(a.body_cut[i].empty()) << "body " << i;
      told.push_back(own.back());
      continue;
    }
    ASSERT_EQ(a.body_cut[i].size(), std::size_t(a.mesh.num_cells()));
    Index decided = 0, crossed = 0;
    for (Index c = 0; c < a.mesh.num_cells(); ++c) {
      const std::uint8_t k = a.body_cut[i][c];
      if (!k) continue;
      ++decided;
      const bool cut = idx[i].crosses(a.mesh, c, Criterion::Exact);
      crossed += cut;
      ASSERT_EQ(k, cut ? 2 : 1) << "body " << i << ", cell " << c;
      ASSERT_GE(a.mesh.level[c], levels[i]) << "body " << i << ", cell " << c;
    }
    EXPECT_GT(crossed, 50) << "body " << i;           // the test sees cut cells decided
    EXPECT_GT(decided - crossed, 50) << "body " << i;  // and uncut ones
    told.push_back({&idx[i], &w[i], true, nullptr, a.body_cut[i]});
  }
  const Mask ma = compute_mask(a.mesh, a.interfaces, told, {});
  const Mask mb = compute_mask(b.mesh, b.interfaces, own, {});
  EXPECT_EQ(ma.cut_cells, mb.cut_cells);
  EXPECT_EQ(ma.cell_inside, mb.cell_inside);
  EXPECT_EQ(ma.node_body, mb.node_body);
  EXPECT_EQ(ma.node_distance, mb.node_distance);
}

}  // namespace

TEST(Mask, TheRefinementsCutTestsAreTheMasksOwn) {
  const Surface s = test::sphere_surface(2.0, 0.5, 0.5, 0.3, 4);
  expect_refinement_cuts_are_the_masks(test::hybrid_mesh(), {&s}, {3});
  // Two bodies at two levels: the first's cells, decided in the pass that
  // makes them, are carried through the second's pass, which splits some of
  // them again.
  const Surface big = test::sphere_surface(0.5, 0.5, 0.5, 0.3, 4), small = test::sphere_surface(0.6, 0.5, 0.5, 0.2, 4);
  expect_refinement_cuts_are_the_masks(make_cartesian({{0, 0, 0}, {1, 1, 1}, {6, 6, 6}}), {&big, &small}, {2, 3});
  // One body not tested in the refinement, either one: the mask tests its
  // cells.
  expect_refinement_cuts_are_the_masks(make_cartesian({{0, 0, 0}, {1, 1, 1}, {6, 6, 6}}), {&big, &small}, {2, 3},
                                       {true, false});
  expect_refinement_cuts_are_the_masks(make_cartesian({{0, 0, 0}, {1, 1, 1}, {6, 6, 6}}), {&big, &small}, {2, 3},
                                       {false, true});
}
