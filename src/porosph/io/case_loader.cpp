#include "porosph/io/case_loader.hpp"

#include <fmt/format.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <new>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "porosph/core/error.hpp"
#include "porosph/io/case_keys.hpp"

namespace porosph {

namespace {

// ---------------------------------------------------------------------------------------------
// Messages
// ---------------------------------------------------------------------------------------------

/// A case file is a few kB (a 10000-vertex polygon some 250 kB); yaml-cpp's nodes take up to
/// some 140 times the text in memory (a 4 MiB file of small maps: 590 MB, 5 s), so a file
/// beyond this is refused before it is read.
constexpr std::uintmax_t kMaxCaseFileBytes = 2u << 20;

/// What the messages of one load name as the file, and the key being read (so that an
/// exception from the YAML library or the allocator is reported at its key).
struct Ctx {
  std::string file;
  mutable std::string at_path;
  mutable int at_line = 0;

  void reading(const std::string& path, int line) const {
    at_path = path;
    at_line = line;
  }
};

[[noreturn]] void fail_at(const Ctx& ctx, int line, const std::string& path,
                          const std::string& msg) {
  std::string where = line > 0 ? fmt::format("{}:{}", ctx.file, line) : ctx.file;
  if (path.empty()) throw InputError(fmt::format("{}: {}", where, msg));
  throw InputError(fmt::format("{}: {}: {}", where, path, msg));
}

int line_of(const YAML::Node& node) { return node.Mark().line + 1; }

std::string num(Real v) { return fmt::format("{}", v); }

std::string vec_text(const Vec2& v) { return fmt::format("[{}, {}]", v[0], v[1]); }

/// Text of the file as a message may quote it: control and non-ASCII bytes escaped (\xNN), cut
/// after `limit` characters, so that a binary file or a megabyte scalar gives a readable line.
/// yaml-cpp's own messages quote the byte they stop at ("unknown escape character: \0").
std::string printable(const std::string& text, std::size_t limit = 60) {
  std::string out;
  for (const char ch : text) {
    if (out.size() >= limit) return out + "...";
    const auto c = static_cast<unsigned char>(ch);
    out += c >= 0x20 && c < 0x7f ? std::string(1, ch) : fmt::format("\\x{:02x}", c);
  }
  return out;
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Sequence:
      return fmt::format("a list of {} item{}", node.size(), node.size() == 1 ? "" : "s");
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar:
      return fmt::format("'{}'", printable(node.Scalar()));
    default:
      return "an undefined value";
  }
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// The keys of the scheme variants removed in favour of the one production scheme
/// (docs/decisions/0014-one-scheme.md): a case that still names one gets told so.
bool is_removed_scheme_key(const std::string& map_path, const std::string& key) {
  if (map_path == "numerics") return key == "pressure_gradient";
  if (map_path != "numerics.ppe") return false;
  for (const char* k : {"operator", "source", "mixed_weight", "reference", "hydrostatic_split",
                        "split_level", "split_layer"})
    if (key == k) return true;
  return false;
}

/// "; did you mean 'x'?" for the closest of `known` within edit distance 2, else "".
std::string suggestion(const std::string& word, const std::vector<std::string>& known) {
  std::size_t best = 3;
  std::string pick;
  for (const auto& k : known) {
    const std::size_t d = edit_distance(word, k);
    if (d < best) {
      best = d;
      pick = k;
    }
  }
  return pick.empty() ? std::string{} : fmt::format("; did you mean '{}'?", pick);
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string join_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// ---------------------------------------------------------------------------------------------
// Ranges, as declared in the registry
// ---------------------------------------------------------------------------------------------

/// A parsed CaseKeyDoc::range for a numeric key.
struct Bound {
  Real lo = -std::numeric_limits<Real>::infinity();
  Real hi = std::numeric_limits<Real>::infinity();
  bool lo_open = true;
  bool hi_open = true;
};

Real parse_number(const std::string& text, const std::string& range) {
  std::size_t used = 0;
  const std::string t = text.substr(text.find_first_not_of(' '));
  const Real v = std::stod(t, &used);
  if (used != t.size()) throw std::logic_error("case key registry: bad range '" + range + "'");
  return v;
}

Bound parse_bound(const std::string& range) {
  Bound b;
  if (range.empty()) return b;
  if (range.front() == '(' || range.front() == '[') {
    const auto comma = range.find(',');
    b.lo_open = range.front() == '(';
    b.hi_open = range.back() == ')';
    b.lo = parse_number(range.substr(1, comma - 1), range);
    b.hi = parse_number(range.substr(comma + 1, range.size() - comma - 2), range);
  } else if (range.rfind(">=", 0) == 0 || range.rfind("<=", 0) == 0) {
    (range[0] == '>' ? b.lo : b.hi) = parse_number(range.substr(2), range);
    (range[0] == '>' ? b.lo_open : b.hi_open) = false;
  } else if (range[0] == '>' || range[0] == '<') {
    (range[0] == '>' ? b.lo : b.hi) = parse_number(range.substr(1), range);
  } else {
    throw std::logic_error("case key registry: bad range '" + range + "'");
  }
  return b;
}

bool within(const Bound& b, Real v) {
  const bool lo_ok = b.lo_open ? v > b.lo : v >= b.lo;
  const bool hi_ok = b.hi_open ? v < b.hi : v <= b.hi;
  return lo_ok && hi_ok;
}

std::string bound_text(const std::string& range) {
  if (range.front() == '(' || range.front() == '[') return "must be in " + range;
  return "must be " + range;
}

// ---------------------------------------------------------------------------------------------
// Scalar and vector values
// ---------------------------------------------------------------------------------------------

/// One value of the case file: its node and its key path.
struct Field {
  const Ctx& ctx;
  YAML::Node node;
  std::string path;
  int key_line = 0;  ///< line of the key it is the value of (a null value has no line of its own)

  [[noreturn]] void fail(const std::string& msg) const {
    fail_at(ctx, node.IsNull() && key_line > 0 ? key_line : line_of(node), path, msg);
  }
};

const CaseKeyDoc& doc_of(const std::string& path) {
  const CaseKeyDoc* doc = find_case_key(normalize_key_path(path));
  if (doc == nullptr) throw std::logic_error("case key not in the registry: " + path);
  return *doc;
}

void check_range(const Field& f, Real v) {
  const std::string& range = doc_of(f.path).range;
  if (!within(parse_bound(range), v)) f.fail(fmt::format("{}, got {}", bound_text(range), v));
}

template <class T>
T scalar_as(const Field& f, const char* what) {
  T v{};
  if (!f.node.IsScalar() || !YAML::convert<T>::decode(f.node, v)) {
    f.fail(fmt::format("expected {}, got {}", what, describe(f.node)));
  }
  return v;
}

void decode(const Field& f, Real& out) {
  out = scalar_as<Real>(f, "a number");
  if (!std::isfinite(out)) f.fail(fmt::format("expected a finite number, got {}", out));
  check_range(f, out);
}

void decode(const Field& f, int& out) {
  out = scalar_as<int>(f, "an integer");
  check_range(f, out);
}

void decode(const Field& f, bool& out) { out = scalar_as<bool>(f, "true or false"); }

void decode(const Field& f, std::string& out) {
  out = scalar_as<std::string>(f, "a string");
  if (out.empty()) f.fail("must not be empty");
}

void expect_list(const Field& f, std::size_t size, const char* what) {
  if (!f.node.IsSequence() || f.node.size() != size) {
    f.fail(fmt::format("expected {}, got {}", what, describe(f.node)));
  }
}

Field item(const Field& f, std::size_t i) {
  Field out{f.ctx, f.node[i], fmt::format("{}[{}]", f.path, i), line_of(f.node)};
  f.ctx.reading(out.path, line_of(out.node));
  return out;
}

void decode(const Field& f, Vec2& out) {
  expect_list(f, 2, "a list of 2 numbers [x, y]");
  for (std::size_t i = 0; i < 2; ++i) {
    const Field c = item(f, i);
    out[static_cast<int>(i)] = scalar_as<Real>(c, "a number");
    if (!std::isfinite(out[static_cast<int>(i)])) c.fail("expected a finite number");
  }
}

void decode(const Field& f, std::array<bool, 2>& out) {
  expect_list(f, 2, "a list of 2 booleans [x, y]");
  for (std::size_t i = 0; i < 2; ++i) out[i] = scalar_as<bool>(item(f, i), "true or false");
}

// ---------------------------------------------------------------------------------------------
// Maps
// ---------------------------------------------------------------------------------------------

/// A map of the case file. Construction rejects keys the registry does not list under this
/// path; finish() rejects keys that are listed but were not read (not used in this variant).
class MapReader {
 public:
  MapReader(const Ctx& ctx, const YAML::Node& node, std::string path, int parent_line)
      : ctx_(ctx),
        node_(absent(node) ? YAML::Node(YAML::NodeType::Map) : node),
        path_(std::move(path)),
        line_(parent_line) {
    if (absent(node)) return;
    line_ = line_of(node_);
    ctx_.reading(path_, line_);
    if (!node_.IsMap()) fail_at(ctx_, line_, path_, "expected a map, got " + describe(node_));
    check_keys();
  }

  MapReader(const Field& f, int parent_line) : MapReader(f.ctx, f.node, f.path, parent_line) {}

  [[nodiscard]] bool has(const std::string& key) const { return bool(node_[key]); }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const Ctx& ctx() const { return ctx_; }
  [[nodiscard]] std::string child(const std::string& key) const { return join_path(path_, key); }

  /// The value under `key`, which must be present.
  [[nodiscard]] Field field(const std::string& key) const {
    if (!has(key)) fail_at(ctx_, line_, child(key), "required key is missing");
    used_.insert(key);
    ctx_.reading(child(key), key_line(key));
    return Field{ctx_, node_[key], child(key), key_line(key)};
  }

  /// A sub-map; absent or null reads as an empty map.
  [[nodiscard]] MapReader map(const std::string& key) const {
    used_.insert(key);
    return MapReader(ctx_, node_[key], child(key), line_);
  }

  template <class T>
  [[nodiscard]] T get(const std::string& key, T fallback) const {
    if (!has(key)) return fallback;
    T v{};
    decode(field(key), v);
    return v;
  }

  template <class T>
  [[nodiscard]] T required(const std::string& key) const {
    T v{};
    decode(field(key), v);
    return v;
  }

  /// Rejects keys that are known but were not read; `why` says why they do not apply.
  void finish(const std::string& why) const {
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      if (used_.count(key) == 0) fail_at(ctx_, line_of(kv.first), child(key), why + "; remove it");
    }
  }

 private:
  static bool absent(const YAML::Node& node) { return !node.IsDefined() || node.IsNull(); }

  [[nodiscard]] int key_line(const std::string& key) const {
    for (const auto& kv : node_) {
      if (kv.first.Scalar() == key) return line_of(kv.first);
    }
    return line_;
  }

  void check_keys() const {
    const std::vector<std::string> known = case_key_children(normalize_key_path(path_));
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      const int at = line_of(kv.first);
      if (!kv.first.IsScalar()) fail_at(ctx_, at, path_, "a key must be a plain name");
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) fail_at(ctx_, at, child(printable(key)), "duplicate key");
      if (std::find(known.begin(), known.end(), key) != known.end()) continue;
      if (is_removed_scheme_key(normalize_key_path(path_), key))
        fail_at(ctx_, at, child(printable(key)),
                "removed with the scheme variants it chose: a case runs the production scheme, "
                "or the paper's with numerics.scheme: wu2020 "
                "(docs/decisions/0014-one-scheme.md)");
      const std::string hint = suggestion(key, known);
      fail_at(
          ctx_, at, child(printable(key)),
          hint.empty() ? "unknown key (known here: " + join(known) + ")" : "unknown key" + hint);
    }
  }

  const Ctx& ctx_;
  YAML::Node node_;
  std::string path_;
  int line_;
  mutable std::set<std::string> used_;
};

// ---------------------------------------------------------------------------------------------
// Choices
// ---------------------------------------------------------------------------------------------

template <class E>
struct Choice {
  const char* name;
  E value;
};

template <class E, std::size_t N>
using Choices = std::array<Choice<E>, N>;

constexpr Choices<KernelKind, 2> kernel_choices() {
  return {{{"cubic_spline", KernelKind::cubic_spline}, {"wendland_c2", KernelKind::wendland_c2}}};
}
constexpr Choices<HScalingKind, 2> h_scaling_choices() {
  return {{{"none", HScalingKind::none}, {"porosity", HScalingKind::porosity}}};
}
constexpr Choices<PorosityReferenceKind, 2> porosity_reference_choices() {
  return {{{"point", PorosityReferenceKind::point}, {"kernel", PorosityReferenceKind::kernel}}};
}
constexpr Choices<TurbulenceKind, 2> turbulence_choices() {
  return {{{"laminar", TurbulenceKind::laminar}, {"smagorinsky", TurbulenceKind::smagorinsky}}};
}
constexpr Choices<SchemeKind, 2> scheme_choices() {
  return {{{"production", SchemeKind::production}, {"wu2020", SchemeKind::wu2020}}};
}
constexpr Choices<PpeSolverKind, 2> solver_choices() {
  return {{{"amg_pcg", PpeSolverKind::amg_pcg}, {"cg_jacobi", PpeSolverKind::cg_jacobi}}};
}
constexpr Choices<InitialVelocityKind, 3> velocity_choices() {
  return {{{"uniform", InitialVelocityKind::uniform},
           {"taylor_green", InitialVelocityKind::taylor_green},
           {"standing_wave", InitialVelocityKind::standing_wave}}};
}
constexpr Choices<PorousClosure, 3> closure_choices() {
  return {{{"wu2020", PorousClosure::wu2020},
           {"direct", PorousClosure::direct},
           {"engelund", PorousClosure::engelund}}};
}

constexpr Choices<DriveProportional, 2> drive_proportional_choices() {
  return {{{"inflow", DriveProportional::inflow}, {"channel", DriveProportional::channel}}};
}

constexpr Choices<WallSlip, 2> slip_choices() {
  return {{{"no_slip", WallSlip::no_slip}, {"free_slip", WallSlip::free_slip}}};
}

constexpr Choices<InflowProfile, 3> profile_choices() {
  return {{{"uniform", InflowProfile::uniform},
           {"log_law", InflowProfile::log_law},
           {"power_law", InflowProfile::power_law}}};
}

template <class E, std::size_t N>
std::vector<std::string> choice_names(const Choices<E, N>& table) {
  std::vector<std::string> names;
  for (const auto& c : table) names.emplace_back(c.name);
  return names;
}

template <class E, std::size_t N>
std::string name_of(const Choices<E, N>& table, E value) {
  for (const auto& c : table) {
    if (c.value == value) return c.name;
  }
  throw std::logic_error("case loader: enum value without a name");
}

template <class E, std::size_t N>
E read_choice(const MapReader& m, const std::string& key, const Choices<E, N>& table, E fallback) {
  const std::vector<std::string> names = choice_names(table);
  if (doc_of(m.child(key)).range != join(names)) {
    throw std::logic_error("case key registry and loader disagree on the choices of " +
                           m.child(key));
  }
  if (!m.has(key)) return fallback;
  const Field f = m.field(key);
  const std::string given = scalar_as<std::string>(f, "a name");
  for (const auto& c : table) {
    if (given == c.name) return c.value;
  }
  f.fail(fmt::format("unknown choice '{}', allowed: {}{}", printable(given), join(names),
                     suggestion(given, names)));
}

// ---------------------------------------------------------------------------------------------
// Shapes
// ---------------------------------------------------------------------------------------------

void check_box_order(const Field& f, const Vec2& lo, const Vec2& hi, const std::string& lo_key) {
  if (hi[0] > lo[0] && hi[1] > lo[1]) return;
  f.fail(fmt::format("must be > {} on each axis (non-zero area), got {} vs {}", lo_key,
                     vec_text(hi), vec_text(lo)));
}

BoxShape read_box(const MapReader& m) {
  BoxShape box{m.required<Vec2>("min"), m.required<Vec2>("max")};
  check_box_order(m.field("max"), box.lo, box.hi, "min");
  m.finish("not used here");
  return box;
}

Real signed_area(const std::vector<Vec2>& v) {
  Real a = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2& p = v[i];
    const Vec2& q = v[(i + 1) % v.size()];
    a += p[0] * q[1] - q[0] * p[1];
  }
  return 0.5 * a;
}

std::array<Vec2, 2> bounds_of(const std::vector<Vec2>& v) {
  std::array<Vec2, 2> b{v.front(), v.front()};
  for (const auto& p : v) {
    for (int d = 0; d < 2; ++d) {
      b[0][d] = std::min(b[0][d], p[d]);
      b[1][d] = std::max(b[1][d], p[d]);
    }
  }
  return b;
}

/// Twice the signed area of the triangle a, b, c: > 0 when c lies left of a -> b, 0 collinear.
Real orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/// For c collinear with a-b: whether it lies on the closed segment.
bool on_segment(const Vec2& a, const Vec2& b, const Vec2& c) {
  return std::min(a[0], b[0]) <= c[0] && c[0] <= std::max(a[0], b[0]) &&
         std::min(a[1], b[1]) <= c[1] && c[1] <= std::max(a[1], b[1]);
}

/// Where the closed segments p0-p1 and q0-q1 meet, if they do; `crossing`: at a point inside
/// both (else one touches the other with an end).
struct Contact {
  Vec2 at;
  bool crossing;
};

std::optional<Contact> segments_meet(const Vec2& p0, const Vec2& p1, const Vec2& q0,
                                     const Vec2& q1) {
  const Real d0 = orient(q0, q1, p0), d1 = orient(q0, q1, p1);
  const Real e0 = orient(p0, p1, q0), e1 = orient(p0, p1, q1);
  if (((d0 > 0 && d1 < 0) || (d0 < 0 && d1 > 0)) && ((e0 > 0 && e1 < 0) || (e0 < 0 && e1 > 0)))
    return Contact{p0 + (d0 / (d0 - d1)) * (p1 - p0), true};
  if (d0 == 0 && on_segment(q0, q1, p0)) return Contact{p0, false};
  if (d1 == 0 && on_segment(q0, q1, p1)) return Contact{p1, false};
  if (e0 == 0 && on_segment(p0, p1, q0)) return Contact{q0, false};
  if (e1 == 0 && on_segment(p0, p1, q1)) return Contact{q1, false};
  return std::nullopt;
}

/// The fill (even-odd rule), the porous outline and the normals of a wall all assume that the
/// outline goes round once: the checks are O(n^2) in the vertices, hence the limit.
constexpr std::size_t kMaxPolygonVertices = 10000;

/// Refuses a polygon that is not simple: a vertex given twice, two edges that cross or touch
/// (other than consecutive edges at their common vertex), or an edge that folds back over the
/// one before it. Edge k runs from vertex k to vertex k + 1 (the last back to vertex 0).
void check_simple(const Field& f, const std::vector<Vec2>& v) {
  const std::size_t n = v.size();
  const auto line_at = [&](std::size_t k) { return line_of(f.node[k]); };
  const auto edge_text = [&](std::size_t k) {
    return fmt::format("[{}]-[{}] ({} to {})", k, (k + 1) % n, vec_text(v[k]),
                       vec_text(v[(k + 1) % n]));
  };
  for (std::size_t j = 1; j < n; ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (v[i].c != v[j].c) continue;
      fail_at(f.ctx, line_at(j), f.path,
              fmt::format("is not a simple polygon: vertex [{}] repeats vertex [{}] {}; the "
                          "outline must go round once without touching itself",
                          j, i, vec_text(v[j])));
    }
  }
  for (std::size_t j = 1; j < n; ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const bool follows = j == i + 1 || (i == 0 && j == n - 1);
      const Vec2 &a = v[i], &b = v[(i + 1) % n], &c = v[j], &d = v[(j + 1) % n];
      std::optional<Contact> at;
      if (!follows) {
        at = segments_meet(a, b, c, d);
      } else {
        // consecutive edges share one vertex; they overlap only if the second folds back
        const Vec2& s = j == i + 1 ? b : a;  // the shared vertex
        const Vec2& p = j == i + 1 ? a : b;  // the other end of edge i
        const Vec2& q = j == i + 1 ? d : c;  // the other end of edge j
        if (orient(p, s, q) == 0 && dot(p - s, q - s) > 0)
          at = Contact{norm2(p - s) < norm2(q - s) ? p : q, false};
      }
      if (!at) continue;
      const char* how = follows ? "overlap up to" : at->crossing ? "cross at" : "touch at";
      fail_at(f.ctx, line_at(j), f.path,
              fmt::format("is not a simple polygon: edges {} and {} {} {}; the outline must go "
                          "round once without crossing or touching itself",
                          edge_text(i), edge_text(j), how, vec_text(at->at)));
    }
  }
}

PolygonShape read_polygon(const Field& f) {
  if (!f.node.IsSequence()) f.fail("expected a list of [x, y] vertices, got " + describe(f.node));
  if (f.node.size() > kMaxPolygonVertices) {
    f.fail(fmt::format("a polygon may have at most {} vertices, got {}", kMaxPolygonVertices,
                       f.node.size()));
  }
  PolygonShape poly;
  for (std::size_t i = 0; i < f.node.size(); ++i) decode(item(f, i), poly.vertices.emplace_back());
  if (poly.vertices.size() < 3) {
    f.fail(fmt::format("a polygon needs at least 3 vertices, got {}", poly.vertices.size()));
  }
  const auto b = bounds_of(poly.vertices);
  const Real scale = (b[1][0] - b[0][0]) * (b[1][1] - b[0][1]);
  if (!(std::abs(signed_area(poly.vertices)) > 1e-12 * scale) || scale <= 0) {
    f.fail("polygon has zero area");
  }
  check_simple(f, poly.vertices);
  return poly;
}

/// The one shape (box or polygon) of a region item.
Shape read_shape(const MapReader& m) {
  const bool box = m.has("box");
  const bool polygon = m.has("polygon");
  if (box && polygon) fail_at(m.ctx(), m.line(), m.path(), "give either box or polygon, not both");
  if (box) return read_box(m.map("box"));
  if (polygon) return read_polygon(m.field("polygon"));
  fail_at(m.ctx(), m.line(), m.path(), "a region needs a shape: box or polygon");
}

std::vector<Vec2> vertices_of(const Shape& shape) {
  if (const auto* b = std::get_if<BoxShape>(&shape)) {
    return {b->lo, {{b->hi[0], b->lo[1]}}, b->hi, {{b->lo[0], b->hi[1]}}};
  }
  return std::get<PolygonShape>(shape).vertices;
}

// ---------------------------------------------------------------------------------------------
// Sections
// ---------------------------------------------------------------------------------------------

DomainSpec read_domain(const MapReader& m) {
  DomainSpec d;
  d.lo = m.required<Vec2>("min");
  d.hi = m.required<Vec2>("max");
  check_box_order(m.field("max"), d.lo, d.hi, "domain.min");
  d.periodic = m.get("periodic", d.periodic);
  return d;
}

PhysicsSpec read_physics(const MapReader& m) {
  PhysicsSpec p;
  p.gravity = m.get("gravity", p.gravity);
  p.slope = m.get("slope", p.slope);
  p.density = m.get("density", p.density);
  p.viscosity = m.get("viscosity", p.viscosity);
  const MapReader t = m.map("turbulence");
  p.turbulence = read_choice(t, "model", turbulence_choices(), p.turbulence);
  p.smagorinsky_cs = t.get("cs", p.smagorinsky_cs);
  return p;
}

PpeSpec read_ppe(const MapReader& m) {
  PpeSpec p;
  p.solver = read_choice(m, "solver", solver_choices(), p.solver);
  p.tolerance = m.get("tolerance", p.tolerance);
  p.max_iterations = m.get("max_iterations", p.max_iterations);
  p.where = SourceRef{m.path(), m.line()};
  return p;
}

ShiftingSpec read_shifting(const MapReader& m) {
  ShiftingSpec s;
  s.enabled = m.get("enabled", s.enabled);
  s.coefficient = m.get("coefficient", s.coefficient);
  return s;
}

PackingSpec read_packing(const MapReader& m) {
  PackingSpec s;
  s.enabled = m.get("enabled", s.enabled);
  s.tolerance = m.get("tolerance", s.tolerance);
  s.max_iterations = m.get("max_iterations", s.max_iterations);
  return s;
}

DampingSpec read_damping(const MapReader& m) {
  DampingSpec d;
  d.duration = m.get("duration", d.duration);
  d.timescale = m.get("timescale", d.timescale);
  return d;
}

NumericsSpec read_numerics(const MapReader& m) {
  NumericsSpec n;
  n.dx = m.required<Real>("dx");
  n.dx_where = SourceRef{m.child("dx"), m.field("dx").key_line};
  n.h_over_dx = m.get("h_over_dx", n.h_over_dx);
  n.kernel = read_choice(m, "kernel", kernel_choices(), n.kernel);
  n.h_scaling = read_choice(m, "h_scaling", h_scaling_choices(), n.h_scaling);
  n.porosity_reference = read_choice(m, "porosity_reference", porosity_reference_choices(),
                                     n.porosity_reference);
  n.cfl = m.get("cfl", n.cfl);
  n.dt_max = m.get("dt_max", n.dt_max);
  n.dt_min = m.get("dt_min", n.dt_min);
  if (n.dt_min >= n.dt_max) {
    if (m.has("dt_min")) {
      m.field("dt_min").fail(
          fmt::format("must be < numerics.dt_max ({}), got {}", n.dt_max, n.dt_min));
    }
    m.field("dt_max").fail(
        fmt::format("must be > numerics.dt_min ({}), got {}", n.dt_min, n.dt_max));
  }
  n.free_surface_threshold = m.get("free_surface_threshold", n.free_surface_threshold);
  n.wall_layers = m.get("wall_layers", n.wall_layers);
  n.ppe = read_ppe(m.map("ppe"));
  n.scheme = read_choice(m, "scheme", scheme_choices(), n.scheme);
  n.shifting = read_shifting(m.map("shifting"));
  // Shifting is part of the production scheme (docs/decisions/0010); the paper's shifts only
  // when asked.
  if (!m.map("shifting").has("enabled")) n.shifting.enabled = n.scheme == SchemeKind::production;
  n.damping = read_damping(m.map("damping"));
  n.packing = read_packing(m.map("packing"));
  return n;
}

/// At most this many grid nodes (8 bytes x ~10 fields each: a few hundred MB).
constexpr double kMaxGridNodes = 4.0e6;

GridSpec read_grid(const MapReader& m) {
  GridSpec g;
  g.lo = m.required<Vec2>("min");
  g.hi = m.required<Vec2>("max");
  g.spacing = m.required<Real>("spacing");
  g.where = SourceRef{m.path(), m.line()};
  std::array<double, 2> count{};
  for (int k = 0; k < 2; ++k) {
    if (!(g.hi[k] > g.lo[k])) {
      m.field("max").fail(fmt::format("must be > output.grid.min on each axis, got {} and {}",
                                      vec_text(g.hi), vec_text(g.lo)));
    }
    count[static_cast<std::size_t>(k)] = std::floor((g.hi[k] - g.lo[k]) / g.spacing + 1e-9) + 1;
  }
  if (count[0] < 2 || count[1] < 2) {
    m.field("spacing").fail(fmt::format("gives {} x {} nodes; the grid needs at least 2 along "
                                        "each axis",
                                        count[0], count[1]));
  }
  if (count[0] * count[1] > kMaxGridNodes) {
    m.field("spacing").fail(fmt::format("gives {} x {} nodes, more than {:g}; use a larger "
                                        "spacing or a smaller box",
                                        count[0], count[1], kMaxGridNodes));
  }
  g.nx = static_cast<int>(count[0]);
  g.ny = static_cast<int>(count[1]);
  m.finish("not used here");
  return g;
}

OutputSpec read_output(const MapReader& m) {
  OutputSpec o;
  o.directory = m.get("directory", o.directory);
  o.interval = m.get("interval", o.interval);
  o.interval_where = SourceRef{m.child("interval"), m.has("interval") ? m.field("interval").key_line
                                                                      : m.line()};
  o.vtk = m.get("vtk", o.vtk);
  o.checkpoint_interval = m.get("checkpoint_interval", o.checkpoint_interval);
  if (m.has("grid")) o.grid = read_grid(m.map("grid"));
  return o;
}

/// flow.damping_zone; the checks against the domain are in check_damping_zone.
DampingZoneSpec read_damping_zone(const MapReader& m) {
  DampingZoneSpec z;
  z.where = SourceRef{m.path(), m.line()};
  z.x_min = m.required<Real>("x_min");
  z.x_max = m.required<Real>("x_max");
  if (!(z.x_max > z.x_min))
    m.field("x_max").fail(
        fmt::format("must be > flow.damping_zone.x_min ({}), got {}", z.x_min, z.x_max));
  z.velocity = m.required<Real>("velocity");
  z.profile = read_choice(m, "profile", profile_choices(), z.profile);
  z.tau = m.get("tau", z.tau);
  z.bed = m.get("bed", z.bed);
  z.depth = m.get("depth", z.depth);
  z.roughness = m.get("roughness", z.roughness);
  z.exponent = m.get("exponent", z.exponent);
  z.spin_up = m.get("spin_up", z.spin_up);
  z.drive_time = m.get("drive_time", z.drive_time);
  z.drive_max = m.get("drive_max", z.drive_max);
  z.drive_proportional = read_choice(m, "drive_proportional", drive_proportional_choices(),
                                     z.drive_proportional);
  if (z.profile != InflowProfile::uniform && !(z.depth > 0)) {
    const std::string why = fmt::format("profile {} needs the water depth (> 0)",
                                        name_of(profile_choices(), z.profile));
    if (m.has("depth")) m.field("depth").fail(why + fmt::format(", got {}", z.depth));
    fail_at(m.ctx(), m.line(), m.child("depth"), why + ": required key is missing");
  }
  if (z.profile == InflowProfile::log_law && !(z.roughness / 30.0 < z.depth))
    m.field("roughness").fail(fmt::format(
        "the roughness length ks / 30 = {} must be below flow.damping_zone.depth ({})",
        z.roughness / 30.0, z.depth));
  return z;
}

FlowSpec read_flow(const MapReader& m) {
  FlowSpec f;
  if (m.has("damping_zone")) f.damping_zone = read_damping_zone(m.map("damping_zone"));
  return f;
}

TimeSpec read_time(const MapReader& m) {
  TimeSpec t;
  t.end = m.required<Real>("end");
  t.end_where = SourceRef{m.child("end"), m.field("end").key_line};
  return t;
}

// ---------------------------------------------------------------------------------------------
// Region lists
// ---------------------------------------------------------------------------------------------

/// Calls read(item) for each item of the list under `key`; absent or null is an empty list.
template <class Read>
void for_each_item(const MapReader& top, const std::string& key, Read read) {
  if (!top.has(key)) return;
  const Field list = top.field(key);
  if (list.node.IsNull()) return;
  if (!list.node.IsSequence()) list.fail("expected a list, got " + describe(list.node));
  for (std::size_t i = 0; i < list.node.size(); ++i) {
    const Field f = item(list, i);
    read(MapReader(f, line_of(list.node)), SourceRef{f.path, line_of(f.node)});
  }
}

InitialVelocitySpec read_initial_velocity(const MapReader& m) {
  InitialVelocitySpec v;
  v.kind = read_choice(m, "type", velocity_choices(), v.kind);
  if (v.kind == InitialVelocityKind::uniform) {
    v.value = m.get("value", v.value);
  } else {
    v.amplitude = m.get("amplitude", v.amplitude);
    v.wavelength = m.get("wavelength", v.wavelength);
    if (v.kind == InitialVelocityKind::standing_wave) v.bed = m.get("bed", v.bed);
  }
  m.finish("not used with type: " + name_of(velocity_choices(), v.kind));
  return v;
}

FluidRegionSpec read_fluid_region(const MapReader& m, SourceRef where) {
  FluidRegionSpec r{read_shape(m), {}, std::move(where)};
  if (m.has("initial_velocity")) {
    r.initial_velocity = read_initial_velocity(m.map("initial_velocity"));
  }
  m.finish("not used here");
  return r;
}

void read_tank_sides(const Field& f, WallRegionSpec& w) {
  if (!f.node.IsSequence()) f.fail("expected a list of sides, got " + describe(f.node));
  if (f.node.size() == 0) f.fail("needs at least one of left, right, bottom, top");
  w.left = w.right = w.bottom = w.top = false;
  const std::vector<std::string> names{"left", "right", "bottom", "top"};
  const std::array<bool*, 4> flags{&w.left, &w.right, &w.bottom, &w.top};
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const Field s = item(f, i);
    const std::string name = scalar_as<std::string>(s, "a side name");
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      s.fail(fmt::format("unknown side '{}', allowed: {}{}", printable(name), join(names),
                         suggestion(name, names)));
    }
    bool& flag = *flags[static_cast<std::size_t>(it - names.begin())];
    if (flag) s.fail(fmt::format("side '{}' is listed twice", name));
    flag = true;
  }
}

WallRegionSpec read_wall_region(const MapReader& m, SourceRef where) {
  WallRegionSpec w;
  w.where = std::move(where);
  w.slip = read_choice(m, "slip", slip_choices(), w.slip);
  if (!m.has("tank")) {
    w.shape = read_shape(m);
    return w;
  }
  if (m.has("box") || m.has("polygon")) {
    fail_at(m.ctx(), m.line(), m.path(), "give one of tank, box, polygon, not several");
  }
  const MapReader t = m.map("tank");
  w.kind = WallKind::tank;
  w.shape = BoxShape{t.required<Vec2>("min"), t.required<Vec2>("max")};
  const auto& box = std::get<BoxShape>(w.shape);
  check_box_order(t.field("max"), box.lo, box.hi, "tank.min");
  if (t.has("sides")) read_tank_sides(t.field("sides"), w);
  t.finish("not used here");
  return w;
}

void read_closure_parameters(const MapReader& m, PorousZoneSpec& z) {
  if (z.closure == PorousClosure::direct) {
    z.kp = m.required<Real>("kp");
    z.cf = m.required<Real>("cf");
    return;
  }
  z.d50 = m.required<Real>("d50");
  if (z.closure == PorousClosure::engelund) {
    z.alpha = m.get("alpha", z.alpha);
    z.beta = m.get("beta", z.beta);
  }
}

PorousZoneSpec read_porous_zone(const MapReader& m, SourceRef where) {
  PorousZoneSpec z;
  z.where = std::move(where);
  z.shape = read_shape(m);
  z.porosity = m.get("porosity", z.porosity);
  z.closure = read_choice(m, "closure", closure_choices(), z.closure);
  read_closure_parameters(m, z);
  m.finish("not used with closure: " + name_of(closure_choices(), z.closure));
  return z;
}

// ---------------------------------------------------------------------------------------------
// Probes
// ---------------------------------------------------------------------------------------------

/// A probe name: it becomes a CSV column prefix or a file name, so only [A-Za-z0-9_.-].
std::string read_probe_name(const MapReader& m) {
  const Field f = m.field("name");
  std::string name;
  decode(f, name);
  for (const char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') continue;
    f.fail(fmt::format("'{}' may hold only letters, digits, '_', '-' and '.' (it names a CSV "
                       "column or file)",
                       printable(name)));
  }
  if (name == "points") f.fail("'points' is reserved (probes/points.csv)");
  return name;
}

ProbePointSpec read_probe_point(const MapReader& m, SourceRef where) {
  ProbePointSpec p{read_probe_name(m), m.required<Vec2>("at"), std::move(where)};
  m.finish("not used here");
  return p;
}

ProbeSectionSpec read_probe_section(const MapReader& m, SourceRef where) {
  ProbeSectionSpec s;
  s.name = read_probe_name(m);
  s.x = m.required<Real>("x");
  s.y_min = m.required<Real>("y_min");
  s.y_max = m.required<Real>("y_max");
  s.count = m.required<int>("count");
  if (!(s.y_max > s.y_min)) {
    m.field("y_max").fail(fmt::format("must be > y_min ({}), got {}", s.y_min, s.y_max));
  }
  s.where = std::move(where);
  m.finish("not used here");
  return s;
}

AveragingSpec read_averaging(const MapReader& m) {
  AveragingSpec a{m.required<Real>("start"), m.required<Real>("end")};
  if (!(a.end > a.start)) {
    m.field("end").fail(fmt::format("must be > probes.averaging.start ({}), got {}", a.start,
                                    a.end));
  }
  return a;
}

/// Each name once within `items` (points and sections have separate name spaces).
template <class T>
void check_unique_names(const Ctx& ctx, const std::vector<T>& items) {
  for (std::size_t j = 0; j < items.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (items[i].name != items[j].name) continue;
      fail_at(ctx, items[j].where.line, items[j].where.path + ".name",
              fmt::format("name '{}' is already used by {}", items[j].name, items[i].where.path));
    }
  }
}

ProbesSpec read_probes(const MapReader& m, const OutputSpec& output) {
  ProbesSpec p;
  p.interval = m.get("interval", output.interval);
  for_each_item(m, "points", [&](const MapReader& r, SourceRef w) {
    p.points.push_back(read_probe_point(r, std::move(w)));
  });
  for_each_item(m, "sections", [&](const MapReader& r, SourceRef w) {
    p.sections.push_back(read_probe_section(r, std::move(w)));
  });
  if (m.has("averaging")) p.averaging = read_averaging(m.map("averaging"));
  check_unique_names(m.ctx(), p.points);
  check_unique_names(m.ctx(), p.sections);
  return p;
}

bool inside_box(const DomainSpec& d, const Vec2& x) {
  const Real eps = 1e-9 * std::max(d.hi[0] - d.lo[0], d.hi[1] - d.lo[1]);
  return x[0] >= d.lo[0] - eps && x[0] <= d.hi[0] + eps && x[1] >= d.lo[1] - eps &&
         x[1] <= d.hi[1] + eps;
}

void check_probes_in_domain(const Ctx& ctx, const CaseSpec& s) {
  const auto& d = s.domain;
  const std::string box = fmt::format("domain.min {} and domain.max {}", vec_text(d.lo),
                                      vec_text(d.hi));
  for (const auto& p : s.probes.points) {
    if (inside_box(d, p.at)) continue;
    fail_at(ctx, p.where.line, p.where.path + ".at",
            fmt::format("point {} is not within {}", vec_text(p.at), box));
  }
  for (const auto& c : s.probes.sections) {
    for (const Vec2 end : {Vec2{{c.x, c.y_min}}, Vec2{{c.x, c.y_max}}}) {
      if (inside_box(d, end)) continue;
      fail_at(ctx, c.where.line, c.where.path,
              fmt::format("section end {} is not within {}", vec_text(end), box));
    }
  }
  if (const auto& g = s.output.grid) {
    for (const Vec2 corner : {g->lo, g->hi}) {
      if (inside_box(d, corner)) continue;
      fail_at(ctx, g->where.line, g->where.path,
              fmt::format("grid corner {} is not within {}", vec_text(corner), box));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Checks across sections
// ---------------------------------------------------------------------------------------------

void check_inside_domain(const Ctx& ctx, const DomainSpec& d, const Shape& shape,
                         const SourceRef& where) {
  const Real eps = 1e-9 * std::max(d.hi[0] - d.lo[0], d.hi[1] - d.lo[1]);
  for (const Vec2& p : vertices_of(shape)) {
    const bool in = p[0] >= d.lo[0] - eps && p[0] <= d.hi[0] + eps && p[1] >= d.lo[1] - eps &&
                    p[1] <= d.hi[1] + eps;
    if (in) continue;
    fail_at(ctx, where.line, where.path,
            fmt::format("lies outside the domain: vertex {} is not within domain.min {} and "
                        "domain.max {}",
                        vec_text(p), vec_text(d.lo), vec_text(d.hi)));
  }
}

void check_tank_in_domain(const Ctx& ctx, const CaseSpec& s, const WallRegionSpec& w) {
  const auto& b = std::get<BoxShape>(w.shape);
  const Real t = s.numerics.wall_layers * s.numerics.dx;
  const auto& d = s.domain;
  const Real eps = 1e-9 * std::max(d.hi[0] - d.lo[0], d.hi[1] - d.lo[1]);
  const std::array<std::pair<const char*, bool>, 4> outside{{
      {"left", w.left && b.lo[0] - t < d.lo[0] - eps},
      {"right", w.right && b.hi[0] + t > d.hi[0] + eps},
      {"bottom", w.bottom && b.lo[1] - t < d.lo[1] - eps},
      {"top", w.top && b.hi[1] + t > d.hi[1] + eps},
  }};
  for (const auto& [side, out] : outside) {
    if (!out) continue;
    fail_at(ctx, w.where.line, w.where.path,
            fmt::format("the {} tank wall ({} m thick: numerics.wall_layers * numerics.dx) lies "
                        "outside the domain",
                        side, t));
  }
}

/// A tank wall must hold the whole kernel support of the fluid beside it (Adami et al. 2012):
/// a fluid particle half a spacing from the wall reaches 2 h - dx / 2 into it. Where a porous
/// zone with numerics.h_scaling: porosity lies beside the wall, its particles' h is
/// h_over_dx dx / sqrt(n) (docs/porous.md §11), and the wall must be that much thicker.
void check_tank_support(const Ctx& ctx, const CaseSpec& s, const WallRegionSpec& w) {
  const auto& b = std::get<BoxShape>(w.shape);
  const Real dx = s.numerics.dx;
  const Real h = s.numerics.h_over_dx * dx;
  const Real t = s.numerics.wall_layers * dx;
  struct Side {
    const char* name;
    bool on;
    int axis;   // the wall's normal axis
    Real face;  // the wall's inner face on that axis
  };
  const std::array<Side, 4> sides{{{"left", w.left, 0, b.lo[0]},
                                   {"right", w.right, 0, b.hi[0]},
                                   {"bottom", w.bottom, 1, b.lo[1]},
                                   {"top", w.top, 1, b.hi[1]}}};
  for (const Side& side : sides) {
    if (!side.on) continue;
    Real scale = 1.0;
    std::string zone_text;
    if (s.numerics.h_scaling == HScalingKind::porosity) {
      for (std::size_t k = 0; k < s.porous.size(); ++k) {
        const auto& z = s.porous[k];
        const Real sz = 1.0 / std::sqrt(z.porosity);
        if (sz <= scale) continue;
        // the zone counts where it comes within its own support of the wall's face, along the
        // wall's extent
        const auto zb = bounds_of(vertices_of(z.shape));
        const int a = side.axis;
        const int o = 1 - a;
        const Real reach = 2.0 * h * sz;
        const bool near = zb[0][a] < side.face + reach && zb[1][a] > side.face - reach &&
                          zb[0][o] < b.hi[o] && zb[1][o] > b.lo[o];
        if (!near) continue;
        scale = sz;
        zone_text = fmt::format(" (h = {} dx / sqrt(n) in porous[{}], n = {}, with "
                                "numerics.h_scaling: porosity)",
                                s.numerics.h_over_dx, k, z.porosity);
      }
    }
    const Real needed = 2.0 * h * scale - 0.5 * dx;
    if (t >= needed - 1e-9 * dx) continue;
    const int layers = static_cast<int>(std::ceil(needed / dx - 1e-9));
    fail_at(ctx, w.where.line, w.where.path,
            fmt::format("the {} tank wall is {:.4g} m thick ({} layers), but the kernel support of "
                        "the fluid beside it{} reaches {:.4g} m into it; set "
                        "numerics.wall_layers to at least {} (and the domain and any porous "
                        "zone in the wall to match)",
                        side.name, t, s.numerics.wall_layers, zone_text, needed, layers));
  }
}

bool boxes_overlap(const Shape& a, const Shape& b) {
  const auto ba = bounds_of(vertices_of(a));
  const auto bb = bounds_of(vertices_of(b));
  for (int d = 0; d < 2; ++d) {
    if (std::min(ba[1][d], bb[1][d]) <= std::max(ba[0][d], bb[0][d])) return false;
  }
  return true;
}

bool same_parameters(const PorousZoneSpec& a, const PorousZoneSpec& b) {
  return a.porosity == b.porosity && a.closure == b.closure && a.d50 == b.d50 && a.kp == b.kp &&
         a.cf == b.cf && a.alpha == b.alpha && a.beta == b.beta;
}

void check_porous_overlaps(const Ctx& ctx, const std::vector<PorousZoneSpec>& zones) {
  for (std::size_t j = 0; j < zones.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (!boxes_overlap(zones[i].shape, zones[j].shape)) continue;
      if (same_parameters(zones[i], zones[j])) continue;
      fail_at(ctx, zones[j].where.line, zones[j].where.path,
              fmt::format("conflicting porous zones {} and {} overlap (their bounding boxes "
                          "intersect and their porosity or closure parameters differ)",
                          zones[i].where.path, zones[j].where.path));
    }
  }
}

void check_damping_zone(const Ctx& ctx, const CaseSpec& s) {
  if (!s.flow.damping_zone) return;
  const DampingZoneSpec& z = *s.flow.damping_zone;
  const auto& d = s.domain;
  if (!d.periodic[0])
    fail_at(ctx, z.where.line, z.where.path,
            "a damping zone needs a periodic x axis (domain.periodic: [true, ...]): it holds the "
            "inflow of a periodic channel");
  const Real eps = 1e-9 * (d.hi[0] - d.lo[0]);
  for (const auto& [key, v] : {std::pair<const char*, Real>{"x_min", z.x_min}, {"x_max", z.x_max}}) {
    if (v >= d.lo[0] - eps && v <= d.hi[0] + eps) continue;
    fail_at(ctx, z.where.line, z.where.path + "." + key,
            fmt::format("{} lies outside the domain (x from {} to {})", v, d.lo[0], d.hi[0]));
  }
  if (z.bed < d.lo[1] || z.bed > d.hi[1])
    fail_at(ctx, z.where.line, z.where.path + ".bed",
            fmt::format("{} lies outside the domain (y from {} to {})", z.bed, d.lo[1], d.hi[1]));
}

void check_case(const Ctx& ctx, const CaseSpec& s) {
  check_damping_zone(ctx, s);
  for (const auto& f : s.fluid) check_inside_domain(ctx, s.domain, f.shape, f.where);
  for (const auto& w : s.walls) {
    if (w.kind == WallKind::tank) {
      check_tank_in_domain(ctx, s, w);
      check_tank_support(ctx, s, w);
    } else {
      check_inside_domain(ctx, s.domain, w.shape, w.where);
    }
  }
  for (const auto& z : s.porous) check_inside_domain(ctx, s.domain, z.shape, z.where);
  check_porous_overlaps(ctx, s.porous);
  check_probes_in_domain(ctx, s);
}

// ---------------------------------------------------------------------------------------------
// The whole case
// ---------------------------------------------------------------------------------------------

YAML::Node parse_yaml(const Ctx& ctx, const std::string& text) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's guard against a stack overflow; its own message says "bad file"
    fail_at(ctx, e.mark.line + 1, "",
            fmt::format("YAML syntax error: lists and maps nested deeper than the parser takes "
                        "(it stopped at depth {})",
                        e.depth()));
  } catch (const YAML::ParserException& e) {
    fail_at(ctx, e.mark.line + 1, "", "YAML syntax error: " + printable(e.msg, 200));
  }
  if (!root.IsDefined() || root.IsNull()) fail_at(ctx, 0, "", "the case file is empty");
  if (!root.IsMap()) {
    fail_at(ctx, line_of(root), "",
            "the top level must be a map of sections (name, domain, ...), got " + describe(root));
  }
  return root;
}

CaseSpec read_case(const Ctx& ctx, const YAML::Node& root) {
  const MapReader top(ctx, root, "", 1);
  CaseSpec s;
  s.source_file = ctx.file;
  s.name = top.get("name", s.name);
  s.domain = read_domain(top.map("domain"));
  s.physics = read_physics(top.map("physics"));
  s.numerics = read_numerics(top.map("numerics"));
  if (!top.has("fluid")) fail_at(ctx, top.line(), "fluid", "required key is missing");
  for_each_item(top, "fluid", [&](const MapReader& m, SourceRef w) {
    s.fluid.push_back(read_fluid_region(m, std::move(w)));
  });
  if (s.fluid.empty()) top.field("fluid").fail("at least one fluid region is required");
  for_each_item(top, "walls", [&](const MapReader& m, SourceRef w) {
    s.walls.push_back(read_wall_region(m, std::move(w)));
  });
  for_each_item(top, "porous", [&](const MapReader& m, SourceRef w) {
    s.porous.push_back(read_porous_zone(m, std::move(w)));
  });
  s.output = read_output(top.map("output"));
  s.probes = read_probes(top.map("probes"), s.output);
  s.flow = read_flow(top.map("flow"));
  s.time = read_time(top.map("time"));
  check_case(ctx, s);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------------

std::string quoted(const std::string& s) {
  YAML::Emitter e;
  e << YAML::DoubleQuoted << s;
  return e.c_str();
}

std::string bool_text(bool b) { return b ? "true" : "false"; }

std::string shape_yaml(const Shape& shape) {
  if (const auto* b = std::get_if<BoxShape>(&shape)) {
    return fmt::format("box: {{min: {}, max: {}}}", vec_text(b->lo), vec_text(b->hi));
  }
  std::string v;
  for (const auto& p : std::get<PolygonShape>(shape).vertices) {
    v += (v.empty() ? "" : ", ") + vec_text(p);
  }
  return "polygon: [" + v + "]";
}

std::string fluid_yaml(const FluidRegionSpec& f) {
  const auto& v = f.initial_velocity;
  std::string iv;
  switch (v.kind) {
    case InitialVelocityKind::uniform:
      iv = fmt::format("{{type: uniform, value: {}}}", vec_text(v.value));
      break;
    case InitialVelocityKind::taylor_green:
      iv = fmt::format("{{type: taylor_green, amplitude: {}, wavelength: {}}}", v.amplitude,
                       v.wavelength);
      break;
    case InitialVelocityKind::standing_wave:
      iv = fmt::format("{{type: standing_wave, amplitude: {}, wavelength: {}, bed: {}}}",
                       v.amplitude, v.wavelength, v.bed);
      break;
  }
  return fmt::format("  - {}\n    initial_velocity: {}\n", shape_yaml(f.shape), iv);
}

std::string wall_yaml(const WallRegionSpec& w) {
  // The slip condition is written only when not the default, so that checkpoints of earlier
  // cases still resume (the fingerprint is a hash of this text).
  const std::string slip = w.slip == WallSlip::no_slip
                               ? std::string()
                               : fmt::format("    slip: {}\n", name_of(slip_choices(), w.slip));
  if (w.kind != WallKind::tank) return fmt::format("  - {}\n{}", shape_yaml(w.shape), slip);
  std::vector<std::string> sides;
  if (w.left) sides.emplace_back("left");
  if (w.right) sides.emplace_back("right");
  if (w.bottom) sides.emplace_back("bottom");
  if (w.top) sides.emplace_back("top");
  const auto& b = std::get<BoxShape>(w.shape);
  return fmt::format("  - tank: {{min: {}, max: {}, sides: [{}]}}\n{}", vec_text(b.lo),
                     vec_text(b.hi), join(sides), slip);
}

std::string porous_yaml(const PorousZoneSpec& z) {
  std::string out = fmt::format("  - {}\n    porosity: {}\n    closure: {}\n", shape_yaml(z.shape),
                                z.porosity, name_of(closure_choices(), z.closure));
  if (z.closure == PorousClosure::direct) {
    return out + fmt::format("    kp: {}\n    cf: {}\n", z.kp, z.cf);
  }
  out += fmt::format("    d50: {}\n", z.d50);
  if (z.closure == PorousClosure::engelund) {
    out += fmt::format("    alpha: {}\n    beta: {}\n", z.alpha, z.beta);
  }
  return out;
}

template <class T, class F>
std::string list_yaml(const std::string& key, const std::vector<T>& items, F item_yaml) {
  if (items.empty()) return key + ": []\n";
  std::string out = key + ":\n";
  for (const auto& i : items) out += item_yaml(i);
  return out;
}

std::string head_yaml(const CaseSpec& s) {
  const auto& d = s.domain;
  const auto& p = s.physics;
  return fmt::format(
      "name: {}\n"
      "domain:\n  min: {}\n  max: {}\n  periodic: [{}, {}]\n"
      "physics:\n  gravity: {}\n  slope: {}\n  density: {}\n  viscosity: {}\n"
      "  turbulence:\n    model: {}\n    cs: {}\n",
      quoted(s.name), vec_text(d.lo), vec_text(d.hi), bool_text(d.periodic[0]),
      bool_text(d.periodic[1]), vec_text(p.gravity), num(p.slope), num(p.density),
      num(p.viscosity), name_of(turbulence_choices(), p.turbulence), num(p.smagorinsky_cs));
}

std::string numerics_yaml(const NumericsSpec& n) {
  const std::string scheme = fmt::format("  scheme: {}\n", name_of(scheme_choices(), n.scheme));
  const std::string ppe = fmt::format("    solver: {}\n", name_of(solver_choices(), n.ppe.solver));
  return fmt::format(
      "numerics:\n  dx: {}\n  h_over_dx: {}\n  kernel: {}\n  h_scaling: {}\n{}  cfl: {}\n  dt_max: {}\n"
      "  dt_min: {}\n  free_surface_threshold: {}\n  wall_layers: {}\n{}"
      "  ppe:\n{}    tolerance: {}\n"
      "    max_iterations: {}\n"
      "  shifting:\n    enabled: {}\n    coefficient: {}\n"
      "  damping:\n    duration: {}\n    timescale: {}\n"
      "  packing:\n    enabled: {}\n    tolerance: {}\n    max_iterations: {}\n",
      num(n.dx), num(n.h_over_dx), name_of(kernel_choices(), n.kernel),
      name_of(h_scaling_choices(), n.h_scaling),
      n.porosity_reference == PorosityReferenceKind::point
          ? std::string()
          : fmt::format("  porosity_reference: {}\n",
                        name_of(porosity_reference_choices(), n.porosity_reference)),
      num(n.cfl), num(n.dt_max), num(n.dt_min), num(n.free_surface_threshold), n.wall_layers,
      scheme, ppe, num(n.ppe.tolerance), n.ppe.max_iterations,
      bool_text(n.shifting.enabled), num(n.shifting.coefficient), num(n.damping.duration),
      num(n.damping.timescale), bool_text(n.packing.enabled), num(n.packing.tolerance),
      n.packing.max_iterations);
}

std::string tail_yaml(const CaseSpec& s) {
  std::string grid;
  if (const auto& g = s.output.grid) {
    grid = fmt::format("  grid: {{min: {}, max: {}, spacing: {}}}\n", vec_text(g->lo),
                       vec_text(g->hi), num(g->spacing));
  }
  return fmt::format(
      "output:\n  directory: {}\n  interval: {}\n  vtk: {}\n  checkpoint_interval: {}\n{}"
      "time:\n  end: {}\n",
      quoted(s.output.directory), num(s.output.interval), bool_text(s.output.vtk),
      num(s.output.checkpoint_interval), grid, num(s.time.end));
}

std::string probes_yaml(const ProbesSpec& p) {
  std::string out = fmt::format("probes:\n  interval: {}\n", num(p.interval));
  if (p.points.empty()) out += "  points: []\n";
  if (!p.points.empty()) out += "  points:\n";
  for (const auto& q : p.points) {
    out += fmt::format("    - {{name: {}, at: {}}}\n", quoted(q.name), vec_text(q.at));
  }
  if (p.sections.empty()) out += "  sections: []\n";
  if (!p.sections.empty()) out += "  sections:\n";
  for (const auto& c : p.sections) {
    out += fmt::format("    - {{name: {}, x: {}, y_min: {}, y_max: {}, count: {}}}\n",
                       quoted(c.name), num(c.x), num(c.y_min), num(c.y_max), c.count);
  }
  if (p.averaging) {
    out += fmt::format("  averaging: {{start: {}, end: {}}}\n", num(p.averaging->start),
                       num(p.averaging->end));
  }
  return out;
}

std::string flow_yaml(const FlowSpec& f) {
  if (!f.damping_zone) return "";
  const DampingZoneSpec& z = *f.damping_zone;
  return fmt::format(
      "flow:\n  damping_zone:\n    x_min: {}\n    x_max: {}\n    velocity: {}\n    profile: {}\n"
      "    tau: {}\n    bed: {}\n    depth: {}\n    roughness: {}\n    exponent: {}\n"
      "    spin_up: {}\n    drive_time: {}\n    drive_max: {}\n{}",
      num(z.x_min), num(z.x_max), num(z.velocity), name_of(profile_choices(), z.profile),
      num(z.tau), num(z.bed), num(z.depth), num(z.roughness), num(z.exponent), num(z.spin_up),
      num(z.drive_time), num(z.drive_max),
      // Written only when not the default, so that checkpoints of earlier cases still resume
      // (the fingerprint is a hash of this text).
      z.drive_proportional == DriveProportional::inflow
          ? std::string()
          : fmt::format("    drive_proportional: {}\n",
                        name_of(drive_proportional_choices(), z.drive_proportional)));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public interface
// ---------------------------------------------------------------------------------------------

CaseSpec load_case_from_string(const std::string& yaml_text, const std::string& source_name) {
  const Ctx ctx{source_name, {}, 0};
  // Whatever the text, the caller sees a case or an InputError: the allocator's and the YAML
  // library's exceptions are reported at the key being read (docs/reliability.md).
  try {
    return read_case(ctx, parse_yaml(ctx, yaml_text));
  } catch (const std::bad_alloc&) {
    fail_at(ctx, ctx.at_line, ctx.at_path, "out of memory while reading the case here");
  } catch (const std::length_error& e) {
    fail_at(ctx, ctx.at_line, ctx.at_path,
            fmt::format("too large to be read here ({})", e.what()));
  } catch (const YAML::Exception& e) {
    fail_at(ctx, e.mark.is_null() ? ctx.at_line : e.mark.line + 1, ctx.at_path,
            "YAML error: " + printable(e.msg, 200));
  }
}

CaseSpec load_case(const std::filesystem::path& file) {
  const Ctx ctx{file.string(), {}, 0};
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    fail_at(ctx, 0, "", "cannot read the case file: no such file");
  }
  if (!std::filesystem::is_regular_file(file, ec)) {
    fail_at(ctx, 0, "", "cannot read the case file: not a regular file");
  }
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (!ec && size > kMaxCaseFileBytes) {
    fail_at(ctx, 0, "",
            fmt::format("the case file has {} bytes, more than the {} a case file may have (is it "
                        "a case file?)",
                        size, kMaxCaseFileBytes));
  }
  std::ifstream in(file, std::ios::binary);
  if (!in.is_open()) fail_at(ctx, 0, "", "cannot read the case file: cannot open it");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail_at(ctx, 0, "", "cannot read the case file: read error");
  return load_case_from_string(text.str(), ctx.file);
}

std::string case_to_yaml(const CaseSpec& spec) {
  std::string out = "# porosph case, fully resolved (every default filled in)";
  std::string from = spec.source_file;
  std::replace(from.begin(), from.end(), '\n', ' ');
  out += from.empty() ? "\n" : " from " + from + "\n";
  out += head_yaml(spec) + numerics_yaml(spec.numerics);
  out += list_yaml("fluid", spec.fluid, fluid_yaml);
  out += list_yaml("walls", spec.walls, wall_yaml);
  out += list_yaml("porous", spec.porous, porous_yaml);
  return out + tail_yaml(spec) + probes_yaml(spec.probes) + flow_yaml(spec.flow);
}

}  // namespace porosph
