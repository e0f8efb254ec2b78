#include "app/config.hpp"

#include <filesystem>
#include <set>
#include <sstream>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "core/error.hpp"

namespace immerse {
namespace {

namespace fs = std::filesystem;

struct Reader {
  std::string file;
  fs::path dir;

  [[noreturn]] void fail(const toml::node* n, const std::string& what) const {
    std::string where;
    if (n && n->source().begin.line) where = "line " + std::to_string(n->source().begin.line) + ": ";
    throw InputError(file, where + what);
  }
  void only_keys(const toml::table& t, const std::string& ctx, std::set<std::string> allowed) const {
    for (const auto& [k, v] : t)
      if (!allowed.count(std::string(k.str())))
        fail(&v, "unknown key '" + (ctx.empty() ? "" : ctx + ".") + std::string(k.str()) + "'");
  }
  const toml::table& table(const toml::node& n, const std::string& key) const {
    if (!n.is_table()) fail(&n, "'" + key + "' must be a table");
    return *n.as_table();
  }
  std::string string(const toml::node& n, const std::string& key) const {
    if (!n.is_string()) fail(&n, "'" + key + "' must be a string");
    return n.as_string()->get();
  }
  std::string path(const toml::node& n, const std::string& key) const {
    const std::string s = string(n, key);
    if (s.empty()) fail(&n, "'" + key + "' is empty");
    const fs::path p(s);
    return p.is_absolute() ? s : (dir / p).lexically_normal().string();
  }
  double number(const toml::node& n, const std::string& key) const {
    if (n.is_integer()) return double(n.as_integer()->get());
    if (!n.is_floating_point()) fail(&n, "'" + key + "' must be a number");
    const double v = n.as_floating_point()->get();
    if (!std::isfinite(v)) fail(&n, "'" + key + "' must be finite");
    return v;
  }
  std::int64_t integer(const toml::node& n, const std::string& key) const {
    if (!n.is_integer()) fail(&n, "'" + key + "' must be an integer");
    return n.as_integer()->get();
  }
  int level(const toml::node& n, const std::string& key) const {
    const std::int64_t l = integer(n, key);
    if (l < 0 || l > kMaxLevel)
      fail(&n, "'" + key + "' = " + std::to_string(l) + " is out of range 0.." + std::to_string(kMaxLevel));
    return int(l);
  }
  std::array<double, 3> vec3(const toml::node& n, const std::string& key) const {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) fail(&n, "'" + key + "' must be an array of 3 numbers");
    return {number((*a)[0], key), number((*a)[1], key), number((*a)[2], key)};
  }
  Placement placement(const toml::node& n, const std::string& key) const {
    const toml::table& t = table(n, key);
    only_keys(t, key, {"scale", "rotate", "translate"});
    Placement p;
    if (const toml::node* s = t.get("scale")) {
      p.scale = number(*s, key + ".scale");
      if (!(p.scale > 0)) fail(s, "'" + key + ".scale' must be positive");
    }
    if (const toml::node* tr = t.get("translate")) p.translate = vec3(*tr, key + ".translate");
    if (const toml::node* rot = t.get("rotate")) {
      const toml::table& rt = table(*rot, key + ".rotate");
      only_keys(rt, key + ".rotate", {"axis", "point", "angle"});
      p.axis = vec3(need(rt, "axis", key + ".rotate"), key + ".rotate.axis");
      if (p.axis == std::array<double, 3>{0, 0, 0}) fail(rot, "'" + key + ".rotate.axis' is zero");
      if (const toml::node* pt = rt.get("point")) p.point = vec3(*pt, key + ".rotate.point");
      p.angle = number(need(rt, "angle", key + ".rotate"), key + ".rotate.angle");
    }
    return p;
  }
  const toml::node& need(const toml::table& t, const std::string& key, const std::string& ctx) const {
    const toml::node* n = t.get(key);
    if (!n) fail(&t, "missing key '" + ctx + "." + key + "'");
    return *n;
  }
};

// -0 is written as 0: TOML reads "-0" as the integer 0, so the stored
// configuration would not read back the same (found by fuzz_config).
double no_negative_zero(double v) { return v == 0 ? 0.0 : v; }

std::string fmt3(const std::array<double, 3>& v) {
  std::ostringstream s;
  s.precision(17);
  s << "[" << no_negative_zero(v[0]) << ", " << no_negative_zero(v[1]) << ", " << no_negative_zero(v[2]) << "]";
  return s.str();
}

}  // namespace

bool parse_criterion(const std::string& s, Criterion& out) {
  if (s == "exact") out = Criterion::Exact;
  else if (s == "bbox") out = Criterion::BBox;
  else return false;
  return true;
}

bool valid_extruded(const std::string& s) {
  return s == "auto" || s == "none" || s == "x" || s == "y" || s == "z";
}

Config load_config(const std::string& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file, "cannot open file");
  toml::table root;
  try {
    root = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    throw InputError(file, "line " + std::to_string(e.source().begin.line) + ": " +
                               std::string(e.description()));
  }
  Reader r{file, fs::absolute(file).parent_path()};
  Config c;
  r.only_keys(root, "", {"background", "body", "box", "refinement", "mask", "output"});

  if (const toml::node* bg = root.get("background")) {
    const toml::table& t = r.table(*bg, "background");
    r.only_keys(t, "background", {"mesh", "cartesian"});
    if (t.get("mesh") && t.get("cartesian"))
      r.fail(bg, "background: give either 'mesh' or 'cartesian', not both");
    if (const toml::node* m = t.get("mesh")) c.mesh = r.path(*m, "background.mesh");
    if (const toml::node* cn = t.get("cartesian")) {
      const toml::table& ct = r.table(*cn, "background.cartesian");
      r.only_keys(ct, "background.cartesian", {"min", "max", "cells"});
      CartesianSpec s;
      s.lo = r.vec3(r.need(ct, "min", "background.cartesian"), "background.cartesian.min");
      s.hi = r.vec3(r.need(ct, "max", "background.cartesian"), "background.cartesian.max");
      const toml::node& cells = r.need(ct, "cells", "background.cartesian");
      const toml::array* a = cells.as_array();
      if (!a || a->size() != 3) r.fail(&cells, "'background.cartesian.cells' must be 3 integers");
      for (int d = 0; d < 3; ++d) {
        s.cells[d] = r.integer((*a)[d], "background.cartesian.cells");
        if (s.cells[d] < 1) r.fail(&cells, "'background.cartesian.cells' must be at least 1");
      }
      c.cartesian = s;
    }
  }

  if (const toml::node* bodies = root.get("body")) {
    const toml::array* a = bodies->as_array();
    if (!a) r.fail(bodies, "'body' must be an array of tables ([[body]])");
    for (const toml::node& b : *a) {
      const toml::table& t = r.table(b, "body");
      r.only_keys(t, "body", {"name", "file", "level", "placement", "placements", "sweep", "bands", "inside_level"});
      BodyConfig bc;
      bc.file = r.path(r.need(t, "file", "body"), "body.file");
      bc.level = r.level(r.need(t, "level", "body"), "body.level");
      if (t.get("placement") && t.get("placements")) r.fail(&t, "give either 'placement' or 'placements', not both");
      if (const toml::node* pl = t.get("placement")) bc.placements.push_back(r.placement(*pl, "body.placement"));
      if (const toml::node* pls = t.get("placements")) {
        const toml::array* a = pls->as_array();
        if (!a || a->empty()) r.fail(pls, "'body.placements' must be a non-empty array of placements");
        for (const toml::node& x : *a) bc.placements.push_back(r.placement(x, "body.placements"));
      }
      if (const toml::node* sw = t.get("sweep")) {
        const toml::table& st = r.table(*sw, "body.sweep");
        r.only_keys(st, "body.sweep", {"parameter", "from", "to", "steps"});
        const Placement base = bc.placements.empty() ? Placement{} : bc.placements.front();
        if (bc.placements.size() > 1) r.fail(sw, "'body.sweep' varies one placement: give 'placement', not 'placements'");
        const std::int64_t steps = r.integer(r.need(st, "steps", "body.sweep"), "body.sweep.steps");
        if (steps < 1 || steps > 10000) r.fail(sw, "'body.sweep.steps' must be 1..10000");
        try {
          bc.placements = sweep(base, r.string(r.need(st, "parameter", "body.sweep"), "body.sweep.parameter"),
                                r.number(r.need(st, "from", "body.sweep"), "body.sweep.from"),
                                r.number(r.need(st, "to", "body.sweep"), "body.sweep.to"), int(steps));
        } catch (const InputError& e) {
          r.fail(sw, e.what());
        }
      }
      if (const toml::node* bands = t.get("bands")) {
        const toml::array* a = bands->as_array();
        if (!a) r.fail(bands, "'body.bands' must be an array of [level, distance] pairs");
        for (const toml::node& x : *a) {
          const toml::array* pair = x.as_array();
          if (!pair || pair->size() != 2) r.fail(&x, "a band is [level, distance]");
          Band band{r.level((*pair)[0], "body.bands level"), r.number((*pair)[1], "body.bands distance")};
          if (!(band.distance > 0)) r.fail(&x, "a band's distance must be positive");
          bc.bands.push_back(band);
        }
      }
      if (const toml::node* il = t.get("inside_level")) bc.inside_level = r.level(*il, "body.inside_level");
      bc.name = t.get("name") ? r.string(*t.get("name"), "body.name")
                              : fs::path(bc.file).stem().string();
      c.bodies.push_back(bc);
    }
  }

  if (const toml::node* boxes = root.get("box")) {
    const toml::array* a = boxes->as_array();
    if (!a) r.fail(boxes, "'box' must be an array of tables ([[box]])");
    for (const toml::node& b : *a) {
      const toml::table& t = r.table(b, "box");
      r.only_keys(t, "box", {"min", "max", "level"});
      BoxRegion box;
      box.lo = r.vec3(r.need(t, "min", "box"), "box.min");
      box.hi = r.vec3(r.need(t, "max", "box"), "box.max");
      box.level = r.level(r.need(t, "level", "box"), "box.level");
      for (int d = 0; d < 3; ++d)
        if (!(box.hi[d] > box.lo[d])) r.fail(&b, "box is inside-out: max must exceed min on every axis");
      c.boxes.push_back(box);
    }
  }

  if (const toml::node* ref = root.get("refinement")) {
    const toml::table& t = r.table(*ref, "refinement");
    r.only_keys(t, "refinement", {"balance", "criterion", "extruded", "memory_limit"});
    if (const toml::node* ml = t.get("memory_limit")) {
      const auto v = ml->value<double>();
      if (!v || ml->is_boolean()) r.fail(ml, "'refinement.memory_limit' must be a number (GiB)");
      if (!(*v > 0) || !std::isfinite(*v)) r.fail(ml, "'refinement.memory_limit' must be a positive number of GiB");
      c.memory_limit = *v;
    }
    if (const toml::node* e = t.get("extruded")) {
      c.extruded = r.string(*e, "refinement.extruded");
      if (!valid_extruded(c.extruded))
        r.fail(e, "'refinement.extruded' must be \"auto\", \"none\", \"x\", \"y\" or \"z\"");
    }
    if (const toml::node* b = t.get("balance")) {
      if (!b->is_boolean()) r.fail(b, "'refinement.balance' must be true or false");
      c.balance = b->as_boolean()->get();
    }
    if (const toml::node* cr = t.get("criterion")) {
      const std::string s = r.string(*cr, "refinement.criterion");
      if (!parse_criterion(s, c.criterion)) r.fail(cr, "'refinement.criterion' must be \"exact\" or \"bbox\", not \"" + s + "\"");
    }
  }

  if (const toml::node* mk = root.get("mask")) {
    const toml::table& t = r.table(*mk, "mask");
    r.only_keys(t, "mask", {"enabled", "distance", "distance_cutoff", "solid_fraction"});
    for (auto [key, dst] : {std::pair{"enabled", &c.mask}, std::pair{"distance", &c.distance},
                            std::pair{"solid_fraction", &c.solid_fraction}})
      if (const toml::node* b = t.get(key)) {
        if (!b->is_boolean()) r.fail(b, "'mask." + std::string(key) + "' must be true or false");
        *dst = b->as_boolean()->get();
      }
    if (const toml::node* d = t.get("distance_cutoff")) {
      c.distance_cutoff = r.number(*d, "mask.distance_cutoff");
      if (!(c.distance_cutoff > 0)) r.fail(d, "'mask.distance_cutoff' must be positive");
    }
  }

  if (const toml::node* out = root.get("output")) {
    const toml::table& t = r.table(*out, "output");
    r.only_keys(t, "output", {"path", "format", "sync"});
    if (const toml::node* b = t.get("sync")) {
      if (!b->is_boolean()) r.fail(b, "'output.sync' must be true or false");
      c.sync = b->as_boolean()->get();
    }
    if (const toml::node* fmt = t.get("format")) {
      c.format = r.string(*fmt, "output.format");
      try {
        parse_format(c.format);
      } catch (const InputError& e) {
        r.fail(fmt, e.what());
      }
    }
    if (const toml::node* p = t.get("path")) {
      if (const toml::array* a = p->as_array()) {
        for (const toml::node& x : *a) c.outputs.push_back(r.path(x, "output.path"));
      } else {
        c.outputs.push_back(r.path(*p, "output.path"));
      }
    }
  }
  return c;
}

void validate(const Config& c, const std::string& origin) {
  if (c.mesh.empty() && !c.cartesian)
    throw InputError(origin, "no background mesh: give --mesh, --cartesian, or [background]");
  if (!c.mesh.empty() && c.cartesian)
    throw InputError(origin, "give either a background mesh file or a Cartesian box, not both");
  if (c.cartesian)
    for (int d = 0; d < 3; ++d) {
      if (c.cartesian->cells[d] < 1) throw InputError(origin, "cartesian: cell counts must be at least 1");
      if (!(c.cartesian->hi[d] > c.cartesian->lo[d]))
        throw InputError(origin, "cartesian box is inside-out: max must exceed min on every axis");
    }
  if (c.outputs.empty()) throw InputError(origin, "no output: give -o OUT.h5 or [output] path");
  for (std::size_t i = 0; i < c.outputs.size(); ++i) {
    Format f;
    try {
      f = c.output_format(i);
    } catch (const InputError& e) {
      throw InputError(origin, e.what());
    }
    check_output_path(c.outputs[i], f);  // fails now, not after the work
  }
  for (const BodyConfig& b : c.bodies)
    if (b.level < 0 || b.level > kMaxLevel)
      throw InputError(origin, "body '" + b.name + "': level out of range 0.." + std::to_string(kMaxLevel));
  for (const BoxRegion& b : c.boxes) {
    if (b.level < 0 || b.level > kMaxLevel)
      throw InputError(origin, "box level out of range 0.." + std::to_string(kMaxLevel));
    for (int d = 0; d < 3; ++d)
      if (!(b.hi[d] > b.lo[d])) throw InputError(origin, "box is inside-out: max must exceed min on every axis");
  }
}

Format Config::output_format(std::size_t i) const {
  return format.empty() ? format_from_path(outputs[i]) : parse_format(format);
}

std::string Config::to_toml() const {
  std::ostringstream s;
  s.precision(17);
  auto q = [](const std::string& x) {
    std::string out = "\"";
    for (char ch : x) {
      const unsigned char c = static_cast<unsigned char>(ch);
      if ((c < 0x20 && c != '\t') || c == 0x7f) {  // control characters are not allowed raw in TOML
        out += "\\u00";
        out += "0123456789ABCDEF"[c >> 4];
        out += "0123456789ABCDEF"[c & 15];
        continue;
      }
      if (ch == '"' || ch == '\\') out += '\\';
      out += ch;
    }
    return out + "\"";
  };
  s << "[background]\n";
  if (cartesian) {
    s << "cartesian = { min = " << fmt3(cartesian->lo) << ", max = " << fmt3(cartesian->hi)
      << ", cells = [" << cartesian->cells[0] << ", " << cartesian->cells[1] << ", "
      << cartesian->cells[2] << "] }\n";
  } else {
    s << "mesh = " << q(mesh) << "\n";
  }
  for (const BodyConfig& b : bodies) {
    s << "\n[[body]]\nname = " << q(b.name) << "\nfile = " << q(b.file) << "\nlevel = " << b.level << "\n";
    if (!b.placements.empty()) {
      s << "placements = [\n";
      for (const Placement& p : b.placements)
        s << "  { scale = " << p.scale << ", rotate = { axis = " << fmt3(p.axis) << ", point = " << fmt3(p.point)
          << ", angle = " << no_negative_zero(p.angle) << " }, translate = " << fmt3(p.translate) << " },\n";
      s << "]\n";
    }
    if (!b.bands.empty()) {
      s << "bands = [";
      for (std::size_t i = 0; i < b.bands.size(); ++i)
        s << (i ? ", " : "") << "[" << b.bands[i].level << ", " << b.bands[i].distance << "]";
      s << "]\n";
    }
    if (b.inside_level > 0) s << "inside_level = " << b.inside_level << "\n";
  }
  for (const BoxRegion& b : boxes)
    s << "\n[[box]]\nmin = " << fmt3(b.lo) << "\nmax = " << fmt3(b.hi) << "\nlevel = " << b.level << "\n";
  s << "\n[refinement]\nbalance = " << (balance ? "true" : "false") << "\ncriterion = "
    << (criterion == Criterion::Exact ? "\"exact\"" : "\"bbox\"") << "\nextruded = " << q(extruded) << "\n";
  if (memory_limit > 0) s << "memory_limit = " << memory_limit << "\n";
  s << "\n[mask]\nenabled = " << (mask ? "true" : "false") << "\ndistance = " << (distance ? "true" : "false")
    << "\n";
  if (std::isfinite(distance_cutoff)) s << "distance_cutoff = " << distance_cutoff << "\n";
  if (solid_fraction) s << "solid_fraction = true\n";
  s << "\n[output]\npath = [";
  for (std::size_t i = 0; i < outputs.size(); ++i) s << (i ? ", " : "") << q(outputs[i]);
  s << "]\n";
  if (!format.empty()) s << "format = " << q(format) << "\n";
  if (!sync) s << "sync = false\n";
  return s.str();
}

}  // namespace immerse
