#include "porosph/io/vtk_writer.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>
#include <type_traits>

#include "porosph/core/error.hpp"
#include "porosph/io/atomic_file.hpp"

namespace porosph {

// The appended block is the in-memory bytes; the header declares LittleEndian.
static_assert(std::endian::native == std::endian::little,
              "vtk_writer writes native bytes and declares them LittleEndian");

namespace {

/// VTK type name of a C++ element type.
template <class T>
constexpr std::string_view vtk_type() {
  if constexpr (std::is_same_v<T, double>)
    return "Float64";
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return "Int64";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "Int32";
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return "UInt8";
  else
    static_assert(sizeof(T) == 0, "unsupported VTK element type");
}

/// Collects DataArray declarations and the raw appended block they point into. Each array in
/// the block is a UInt64 byte count followed by the values; `offset` is measured from the
/// first byte after the '_' marker.
class AppendedBuilder {
 public:
  /// Declares an array of `comps` components and appends its values. Returns the XML element.
  template <class T>
  std::string add(std::string_view name, int comps, const std::vector<T>& values,
                  std::string_view extra = "") {
    std::string xml = fmt::format(
        "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"{} format=\"appended\" "
        "offset=\"{}\"/>\n",
        vtk_type<T>(), name, comps, extra, blob_.size());
    const std::uint64_t nbytes = values.size() * sizeof(T);
    append_bytes(&nbytes, sizeof nbytes);
    append_bytes(values.data(), nbytes);
    return xml;
  }

  [[nodiscard]] const std::string& blob() const { return blob_; }

 private:
  void append_bytes(const void* src, std::size_t count) {
    if (count > 0) blob_.append(static_cast<const char*>(src), count);
  }
  std::string blob_;
};

/// Slots of the particles of kind `which`, in store order.
std::vector<std::size_t> select(const ParticleStore& ps, ParticleKind which) {
  std::vector<std::size_t> sel;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.kind[i] == which) sel.push_back(i);
  return sel;
}

/// field[sel[k]] for every k, converted to T.
template <class T, class Field>
std::vector<T> gather(const std::vector<Field>& field, const std::vector<std::size_t>& sel) {
  std::vector<T> out;
  out.reserve(sel.size());
  for (std::size_t i : sel) out.push_back(static_cast<T>(field[i]));
  return out;
}

/// Interleaved (x, y, 0) triples of f(i) for every selected slot.
template <class F>
std::vector<double> gather_vec3(const std::vector<std::size_t>& sel, F f) {
  std::vector<double> out;
  out.reserve(3 * sel.size());
  for (std::size_t i : sel) {
    const VecD v = f(i);
    out.insert(out.end(), {v[0], v[1], 0.0});
  }
  return out;
}

/// The PointData element with every particle field.
std::string point_data(AppendedBuilder& ab, const ParticleStore& ps,
                       const std::vector<std::size_t>& sel) {
  std::string x = "<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n";
  x += ab.add("id", 1, gather<std::int64_t>(ps.id, sel));
  x += ab.add("velocity", 3, gather_vec3(sel, [&](std::size_t i) { return ps.u[i]; }));
  x += ab.add("pressure", 1, gather<double>(ps.p, sel));
  x += ab.add("density", 1, gather<double>(ps.rho, sel));
  x += ab.add("porosity", 1, gather<double>(ps.n, sel));
  // numerics.porosity_reference kernel: what rho* is compared with (docs/porous.md §12); only
  // written where it differs from the porosity somewhere.
  if (ps.n_ref.size() == ps.n.size() && ps.n_ref != ps.n)
    x += ab.add("reference_porosity", 1, gather<double>(ps.n_ref, sel));
  x += ab.add("zone", 1, gather<std::int32_t>(ps.zone, sel));
  x += ab.add("surface", 1, gather<std::uint8_t>(ps.surface, sel));
  x += ab.add("superficial_velocity", 3,
              gather_vec3(sel, [&](std::size_t i) { return ps.n[i] * ps.u[i]; }));
  x += ab.add("div_u", 1, gather<double>(ps.div_u, sel));
  x += ab.add("kind", 1, gather<std::uint8_t>(ps.kind, sel));
  return x + "</PointData>\n";
}

/// Points (z = 0) and one vertex cell per point.
std::string geometry(AppendedBuilder& ab, const ParticleStore& ps,
                     const std::vector<std::size_t>& sel) {
  std::vector<std::int64_t> conn(sel.size());
  std::vector<std::int64_t> offs(sel.size());
  for (std::size_t k = 0; k < sel.size(); ++k) {
    conn[k] = static_cast<std::int64_t>(k);
    offs[k] = static_cast<std::int64_t>(k + 1);
  }
  std::string x = "<Points>\n";
  x += ab.add("Points", 3, gather_vec3(sel, [&](std::size_t i) { return ps.r[i]; }));
  x += "</Points>\n<Verts>\n";
  x += ab.add("connectivity", 1, conn);
  x += ab.add("offsets", 1, offs);
  return x + "</Verts>\n";
}

/// Escapes the characters that may not appear inside a double-quoted XML attribute.
std::string xml_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// Inverse of xml_escape for the five predefined entities.
std::string xml_unescape(std::string_view s) {
  static constexpr std::pair<std::string_view, char> kEntities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    bool matched = false;
    for (const auto& [ent, ch] : kEntities) {
      if (s.substr(i, ent.size()) == ent) {
        out += ch;
        i += ent.size();
        matched = true;
        break;
      }
    }
    if (!matched) out += s[i++];
  }
  return out;
}

/// Reads attribute `name` of one XML element line into `value`; false if it is absent.
bool attribute(std::string_view line, std::string_view name, std::string& value) {
  const std::string key = fmt::format(" {}=\"", name);
  const std::size_t b = line.find(key);
  if (b == std::string_view::npos) return false;
  const std::size_t start = b + key.size();
  const std::size_t e = line.find('"', start);
  if (e == std::string_view::npos) return false;
  value = xml_unescape(line.substr(start, e - start));
  return true;
}

}  // namespace

void write_vtp(const std::filesystem::path& file, const ParticleStore& ps, ParticleKind which,
               Real time) {
  const std::vector<std::size_t> sel = select(ps, which);
  AppendedBuilder ab;
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n<PolyData>\n<FieldData>\n";
  xml += ab.add("TIME", 1, std::vector<double>{time}, " NumberOfTuples=\"1\"");
  xml += fmt::format(
      "</FieldData>\n<Piece NumberOfPoints=\"{0}\" NumberOfVerts=\"{0}\" NumberOfLines=\"0\" "
      "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
      sel.size());
  xml += point_data(ab, ps, sel);
  xml += geometry(ab, ps, sel);
  xml += "</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
  xml += ab.blob();
  xml += "\n</AppendedData>\n</VTKFile>\n";
  write_file_atomic(file, xml);
}

PvdSeries::PvdSeries(std::filesystem::path pvd_file) : file_(std::move(pvd_file)) {}

void PvdSeries::add(Real time, const std::string& vtp_relative_path) {
  entries_.emplace_back(time, vtp_relative_path);
  try {
    write();
  } catch (...) {
    entries_.pop_back();  // keep memory and disk in agreement
    throw;
  }
}

void PvdSeries::truncate_after(Real time) {
  const auto later = [time](const Entry& e) { return e.first > time; };
  if (std::erase_if(entries_, later) > 0) write();
}

void PvdSeries::write() const {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "<Collection>\n";
  for (const auto& [t, path] : entries_) {
    // %.17g round-trips a double exactly, so resume() gives back the same times.
    xml += fmt::format("<DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t,
                       xml_escape(path));
  }
  xml += "</Collection>\n</VTKFile>\n";
  write_file_atomic(file_, xml);
}

PvdSeries PvdSeries::resume(const std::filesystem::path& pvd_file) {
  std::ifstream in(pvd_file);
  if (!in)
    throw IoError(fmt::format("cannot read '{}': no such file or not readable", pvd_file.string()));
  PvdSeries series(pvd_file);
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    if (line.find("<DataSet") == std::string::npos) continue;
    std::string t;
    std::string path;
    if (!attribute(line, "timestep", t) || !attribute(line, "file", path))
      throw IoError(
          fmt::format("'{}' line {}: malformed DataSet element", pvd_file.string(), lineno));
    std::istringstream ts(t);
    Real time = 0;
    if (!(ts >> time))
      throw IoError(fmt::format("'{}' line {}: bad timestep '{}'", pvd_file.string(), lineno, t));
    series.entries_.emplace_back(time, path);
  }
  if (in.bad()) throw IoError(fmt::format("cannot read '{}'", pvd_file.string()));
  return series;
}

}  // namespace porosph
