#include "support/random_cases.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

namespace immerse::test {
namespace {

// Six significant digits, so that a printed case parses back to itself.
double round6(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return std::strtod(b, nullptr);
}

std::array<double, 4> random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  std::array<double, 4> q;
  double l = 0;
  for (double& v : q) l += (v = n(rng)) * v;
  for (double& v : q) v /= std::sqrt(l);
  return q;
}

template <class T>
void put(std::ostringstream& o, const char* key, std::initializer_list<T> v) {
  o << ' ' << key << '=';
  bool first = true;
  for (T x : v) {
    o << (first ? "" : ",") << x;
    first = false;
  }
}

}  // namespace

RandomCase random_case(unsigned seed) {
  std::mt19937 rng(seed);
  auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto I = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  RandomCase c;
  c.seed = seed;
  MeshSpec& m = c.mesh;
  m.size = {U(1.5, 3.5), U(0.6, 1.4), U(0.6, 1.4)};
  m.cuts[0] = m.size[0] * U(0.2, 0.4);
  m.cuts[1] = m.cuts[0] + m.size[0] * U(0.2, 0.4);
  m.order = I(0, 5);
  m.h = U(0.2, 0.45);
  m.nx = I(2, 6);
  m.ny = I(2, 6);
  m.nz = I(2, 5);
  static const int algorithms[] = {1, 2, 5, 6};
  m.algorithm = algorithms[I(0, 3)];
  m.seed = I(1, 1000000);
  m.version = I(0, 1) ? 41 : 22;
  m.binary = I(0, 1);
  if (I(0, 3) == 0) m.rotation = random_rotation(rng);
  if (I(0, 2) > 0) {
    c.distort = U(0.05, 0.3);
    c.distort_seed = unsigned(I(1, 1000000));
  }
  c.criterion = I(0, 4) == 0 ? Criterion::BBox : Criterion::Exact;
  c.solid_fraction = I(0, 3) == 0;

  // Where things go: the rotated box's bounding box, grown by a tenth, so
  // that some bodies and boxes stick out of the domain.
  const auto R = rotation_matrix(m.rotation);
  std::array<double, 3> lo{}, hi{}, mid{m.size[0] / 2, m.size[1] / 2, m.size[2] / 2};
  for (int d = 0; d < 3; ++d) {
    double ext = 0;
    for (int e = 0; e < 3; ++e) ext += std::fabs(R[3 * d + e]) * m.size[e] / 2;
    lo[d] = mid[d] - 1.1 * ext;
    hi[d] = mid[d] + 1.1 * ext;
  }
  const double small = std::min({m.size[0], m.size[1], m.size[2]});
  for (int k = I(0, 3) == 0 ? I(1, 2) : 0; k > 0; --k) {
    BoxSpec b;
    for (int d = 0; d < 3; ++d) {
      const double a = U(lo[d], hi[d]), w = U(0.1, 0.5) * (hi[d] - lo[d]);
      b.lo[d] = a - w / 2;
      b.hi[d] = a + w / 2;
    }
    b.level = I(1, 2);
    c.boxes.push_back(b);
  }
  static const int counts[] = {0, 1, 1, 1, 1, 2, 2, 2, 3, 3};
  for (int k = counts[I(0, 9)]; k > 0; --k) {
    BodySpec b;
    b.kind = BodyKind(I(0, 3));
    for (int d = 0; d < 3; ++d) b.centre[d] = U(lo[d], hi[d]);
    b.rotation = random_rotation(rng);
    switch (b.kind) {
      case BodyKind::Sphere:
        b.size = {small * U(0.08, 0.35), 0, 0};
        b.resolution = I(1, 3);
        break;
      case BodyKind::Torus: {
        const double R0 = small * U(0.15, 0.4);
        b.size = {R0, R0 * U(0.15, 0.45), 0};
        b.resolution = I(12, 48);
        break;
      }
      case BodyKind::Airfoil:
        b.size = {small * U(0.3, 1.0), small * U(0.15, 0.8), U(0.06, 0.2)};
        b.resolution = I(16, 80);
        break;
      case BodyKind::Plate:
        b.size = {small * U(0.1, 0.5), small * U(0.1, 0.5), small * U(0.002, 0.03)};
        break;
    }
    b.level = I(1, 3);
    c.bodies.push_back(b);
  }
  return parse_case(to_string(c));  // exactly what the printed line says
}

std::string to_string(const RandomCase& c) {
  std::ostringstream o;
  o.precision(6);
  o << "seed=" << c.seed;
  const MeshSpec& m = c.mesh;
  put(o, "size", {m.size[0], m.size[1], m.size[2]});
  put(o, "cuts", {m.cuts[0], m.cuts[1]});
  put(o, "gmsh", {m.order, m.nx, m.ny, m.nz, m.algorithm, m.seed, m.version, m.binary});
  put(o, "h", {m.h});
  if (m.rotation != std::array<double, 4>{1, 0, 0, 0})
    put(o, "rotate", {m.rotation[0], m.rotation[1], m.rotation[2], m.rotation[3]});
  if (c.distort > 0) put(o, "distort", {c.distort, double(c.distort_seed)});
  if (c.criterion == Criterion::BBox) o << " criterion=bbox";
  if (c.solid_fraction) o << " fraction=1";
  for (const BoxSpec& b : c.boxes)
    put(o, "box", {b.lo[0], b.lo[1], b.lo[2], b.hi[0], b.hi[1], b.hi[2], double(b.level)});
  for (const BodySpec& b : c.bodies) {
    put(o, body_kind_name(b.kind), {b.centre[0], b.centre[1], b.centre[2], b.rotation[0], b.rotation[1], b.rotation[2], b.rotation[3],
                b.size[0], b.size[1], b.size[2], double(b.resolution), double(b.level)});
  }
  return o.str();
}

RandomCase parse_case(const std::string& line) {
  RandomCase c;
  std::istringstream in(line);
  std::string tok;
  while (in >> tok) {
    const auto eq = tok.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("no '=' in '" + tok + "'");
    const std::string key = tok.substr(0, eq);
    if (key == "criterion") {  // the one word value
      if (tok.substr(eq + 1) != "bbox") throw std::invalid_argument("criterion is 'bbox' or left out");
      c.criterion = Criterion::BBox;
      continue;
    }
    std::vector<double> v;
    std::istringstream vs(tok.substr(eq + 1));
    for (std::string x; std::getline(vs, x, ',');) {
      char* end = nullptr;
      v.push_back(std::strtod(x.c_str(), &end));
      if (x.empty() || *end) throw std::invalid_argument("bad number '" + x + "' in '" + tok + "'");
    }
    auto need = [&](std::size_t n) {
      if (v.size() != n) throw std::invalid_argument("'" + key + "' takes " + std::to_string(n) + " values");
    };
    MeshSpec& m = c.mesh;
    BodyKind kind;
    if (key == "seed") need(1), c.seed = unsigned(v[0]);
    else if (key == "size") need(3), m.size = {v[0], v[1], v[2]};
    else if (key == "cuts") need(2), m.cuts = {v[0], v[1]};
    else if (key == "gmsh") {
      need(8);
      m.order = int(v[0]), m.nx = int(v[1]), m.ny = int(v[2]), m.nz = int(v[3]);
      m.algorithm = int(v[4]), m.seed = int(v[5]), m.version = int(v[6]), m.binary = int(v[7]);
    } else if (key == "h") need(1), m.h = v[0];
    else if (key == "rotate") need(4), m.rotation = {v[0], v[1], v[2], v[3]};
    else if (key == "distort") need(2), c.distort = v[0], c.distort_seed = unsigned(v[1]);
    else if (key == "fraction") need(1), c.solid_fraction = v[0] != 0;
    else if (key == "box") {
      need(7);
      c.boxes.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, int(v[6])});
    } else if (parse_body_kind(key, &kind)) {
      need(12);
      BodySpec b;
      b.kind = kind;
      b.centre = {v[0], v[1], v[2]};
      b.rotation = {v[3], v[4], v[5], v[6]};
      b.size = {v[7], v[8], v[9]};
      b.resolution = int(v[10]);
      b.level = int(v[11]);
      c.bodies.push_back(b);
    } else {
      throw std::invalid_argument("unknown key '" + key + "'");
    }
  }
  return c;
}

std::vector<RandomCase> simpler_cases(const RandomCase& c) {
  std::vector<RandomCase> out;
  auto add = [&](auto change) {
    RandomCase s = c;
    change(s);
    out.push_back(s);
  };
  for (std::size_t i = 0; i < c.bodies.size(); ++i) add([&](RandomCase& s) { s.bodies.erase(s.bodies.begin() + i); });
  for (std::size_t i = 0; i < c.boxes.size(); ++i) add([&](RandomCase& s) { s.boxes.erase(s.boxes.begin() + i); });
  for (std::size_t i = 0; i < c.bodies.size(); ++i)
    if (c.bodies[i].level > 1) add([&](RandomCase& s) { --s.bodies[i].level; });
  for (std::size_t i = 0; i < c.boxes.size(); ++i)
    if (c.boxes[i].level > 1) add([&](RandomCase& s) { --s.boxes[i].level; });
  if (c.distort > 0) add([](RandomCase& s) { s.distort = 0, s.distort_seed = 0; });
  if (c.mesh.rotation != std::array<double, 4>{1, 0, 0, 0}) add([](RandomCase& s) { s.mesh.rotation = {1, 0, 0, 0}; });
  if (c.criterion != Criterion::Exact) add([](RandomCase& s) { s.criterion = Criterion::Exact; });
  if (c.solid_fraction) add([](RandomCase& s) { s.solid_fraction = false; });
  if (c.mesh.h < 0.6) add([](RandomCase& s) { s.mesh.h = round6(std::min(0.6, s.mesh.h * 1.5)); });
  if (c.mesh.nx > 1) add([](RandomCase& s) { --s.mesh.nx; });
  if (c.mesh.ny > 1) add([](RandomCase& s) { --s.mesh.ny; });
  if (c.mesh.nz > 1) add([](RandomCase& s) { --s.mesh.nz; });
  for (std::size_t i = 0; i < c.bodies.size(); ++i) {
    const BodySpec& b = c.bodies[i];
    const int lowest = b.kind == BodyKind::Sphere ? 0 : b.kind == BodyKind::Torus ? 8 : b.kind == BodyKind::Airfoil ? 8 : 1;
    if (b.resolution > lowest)
      add([&](RandomCase& s) {
        int& r = s.bodies[i].resolution;
        r = s.bodies[i].kind == BodyKind::Sphere ? r - 1 : std::max(lowest, r * 2 / 3);
      });
  }
  return out;
}

RandomCase shrink(const RandomCase& c, const std::function<bool(const RandomCase&)>& fails, int budget) {
  RandomCase cur = c;
  for (bool progress = true; progress && budget > 0;) {
    progress = false;
    for (const RandomCase& s : simpler_cases(cur)) {
      if (budget-- <= 0) break;
      if (fails(s)) {
        cur = s;
        progress = true;
        break;
      }
    }
  }
  return cur;
}

}  // namespace immerse::test
