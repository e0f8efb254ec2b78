#include "support/fixtures.hpp"

#include <cmath>
#include <algorithm>
#include <map>

#include "io/mesh_input.hpp"
#include "mesh/measures.hpp"

namespace immerse::test {

Mesh reference_cell(CellType t) {
  static const double tet[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  static const double pyr[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}};
  static const double pri[6][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  static const double hex[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                   {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const double(*p)[3] = t == CellType::Tet ? tet : t == CellType::Pyramid ? pyr : t == CellType::Prism ? pri : hex;
  Mesh m;
  const ShapeDef& s = shape(t);
  Index v[8];
  for (int k = 0; k < s.corners; ++k) v[k] = m.add_node(p[k][0], p[k][1], p[k][2]);
  m.add_cell(t, {v, std::size_t(s.corners)}, 0, 1);
  for (int f = 0; f < s.faces; ++f) {
    m.boundary.cell.push_back(0);
    m.boundary.face.push_back(std::int8_t(f));
    m.boundary.tag.push_back(f + 1);
    m.patches.push_back({f + 1, "face" + std::to_string(f)});
  }
  return m;
}

namespace {

void distort(Mesh& m, double amount, unsigned seed, bool keep_boundary) {
  std::vector<char> fixed(m.num_nodes(), 0);
  if (keep_boundary) {
    Index fn[4];
    for (std::size_t i = 0; i < m.boundary.size(); ++i) {
      const int n = face_nodes(m, m.boundary.cell[i], m.boundary.face[i], fn);
      for (int k = 0; k < n; ++k) fixed[fn[k]] = 1;
    }
  }
  // Local size per node: the smallest size of the cells around it.
  std::vector<double> h(m.num_nodes(), INFINITY);
  for (Index c = 0; c < m.num_cells(); ++c) {
    const double hc = cell_size(m, c);
    for (Index n : m.cell_nodes(c)) h[n] = std::min(h[n], hc);
  }
  const auto orig = m.xyz;
  for (double a = amount; a > 1e-4; a /= 2) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    m.xyz = orig;
    for (Index n = 0; n < m.num_nodes(); ++n)
      for (int d = 0; d < 3; ++d) {
        const double r = u(rng);
        if (!fixed[n]) m.xyz[3 * n + d] += a * h[n] * r;
      }
    bool ok = true;
    for (Index c = 0; c < m.num_cells() && ok; ++c) ok = cell_volume(m, c) > 0;
    if (ok) return;
  }
  m.xyz = orig;
}

}  // namespace

void distort_interior(Mesh& m, double amount, unsigned seed) { distort(m, amount, seed, true); }
void distort_all(Mesh& m, double amount, unsigned seed) { distort(m, amount, seed, false); }

Mesh hybrid_mesh() {
  // Meshed once per process: the Gmsh SDK (Debian 4.8) aborts when a .geo is
  // meshed a second time after gmsh::finalize().
  static const Mesh m = read_gmsh(source_path("examples/hybrid/hybrid.geo"));
  return m;
}

Surface sphere_surface(double cx, double cy, double cz, double r, int subdivisions) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<std::array<double, 3>> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                          {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                          {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  auto normalise = [](std::array<double, 3> p) {
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    return std::array<double, 3>{p[0] / l, p[1] / l, p[2] / l};
  };
  for (auto& p : v) p = normalise(p);
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto m = [&](int a, int b) {
      auto k = std::minmax(a, b);
      auto it = mid.find(k);
      if (it != mid.end()) return it->second;
      std::array<double, 3> p;
      for (int d = 0; d < 3; ++d) p[d] = (v[a][d] + v[b][d]) / 2;
      v.push_back(normalise(p));
      return mid[k] = int(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (auto [a, b, c] : f) {
      const int ab = m(a, b), bc = m(b, c);
      const int ca = m(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = g;
  }
  Surface s;
  s.file = "sphere";
  for (auto [a, b, c] : f)
    for (int i : {a, b, c}) {
      s.tri.push_back(cx + r * v[i][0]);
      s.tri.push_back(cy + r * v[i][1]);
      s.tri.push_back(cz + r * v[i][2]);
    }
  return s;
}

Surface torus_surface(double cx, double cy, double cz, double R, double r, int nu, int nv) {
  Surface s;
  s.file = "torus";
  auto P = [&](int i, int j) {
    const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
    return std::array<double, 3>{cx + (R + r * std::cos(v)) * std::cos(u), cy + (R + r * std::cos(v)) * std::sin(u),
                                 cz + r * std::sin(v)};
  };
  auto add = [&](const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& c) {
    for (const auto* p : {&a, &b, &c}) s.tri.insert(s.tri.end(), p->begin(), p->end());
  };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const auto a = P(i, j), b = P(i + 1, j), c = P(i + 1, j + 1), d = P(i, j + 1);
      add(a, b, c);  // (u, v) increasing gives the outward normal
      add(a, c, d);
    }
  return s;
}

double naca_half_thickness(double t, double chord, double x) {
  const double u = x / chord;
  if (u <= 0 || u >= 1) return 0;
  // Closed trailing edge (-0.1036), as scripts/make_airfoil_stl.py.
  return chord * 5 * t * (0.2969 * std::sqrt(u) - 0.1260 * u - 0.3516 * u * u + 0.2843 * u * u * u - 0.1036 * u * u * u * u);
}

Surface naca_surface(double t, double chord, int n, double y0, double y1) {
  // Stations by cosine spacing; upper (z > 0) and lower surfaces meet at both ends.
  std::vector<std::array<double, 2>> up, lo;
  for (int i = 0; i <= n; ++i) {
    const double x = chord * 0.5 * (1 - std::cos(M_PI * i / n));
    const double h = i == n ? 0 : naca_half_thickness(t, chord, x);
    up.push_back({x, h});
    lo.push_back({x, -h});
  }
  Surface s;
  s.file = "naca";
  auto add = [&](std::array<double, 3> a, std::array<double, 3> b, std::array<double, 3> c) {
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double cr[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    if (cr[0] == 0 && cr[1] == 0 && cr[2] == 0) return;  // where upper and lower meet
    for (const auto* p : {&a, &c, &b}) s.tri.insert(s.tri.end(), p->begin(), p->end());  // outward
  };
  auto P = [](const std::array<double, 2>& q, double y) { return std::array<double, 3>{q[0], y, q[1]}; };
  for (int i = 0; i < n; ++i) {
    // Upper and lower skins between stations i and i+1; outward normals.
    add(P(up[i], y0), P(up[i], y1), P(up[i + 1], y1));
    add(P(up[i], y0), P(up[i + 1], y1), P(up[i + 1], y0));
    add(P(lo[i], y0), P(lo[i + 1], y1), P(lo[i], y1));
    add(P(lo[i], y0), P(lo[i + 1], y0), P(lo[i + 1], y1));
    // End caps.
    add(P(up[i], y0), P(up[i + 1], y0), P(lo[i + 1], y0));
    add(P(up[i], y0), P(lo[i + 1], y0), P(lo[i], y0));
    add(P(up[i], y1), P(lo[i + 1], y1), P(up[i + 1], y1));
    add(P(up[i], y1), P(lo[i], y1), P(lo[i + 1], y1));
  }
  return s;
}

}  // namespace immerse::test
