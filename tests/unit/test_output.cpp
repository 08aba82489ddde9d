// Tests of io/atomic_file, io/vtk_writer and io/csv_writer.
//
// The .vtp is checked by parsing its raw appended block back here (the oracle is the
// ParticleStore it was written from); tests/python/check_vtk_readback.py checks the same format
// with VTK's own reader. Each test works in its own scratch folder under the build tree.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../test_support.hpp"
#include "porosph/core/error.hpp"
#include "porosph/io/atomic_file.hpp"
#include "porosph/io/csv_writer.hpp"
#include "porosph/io/vtk_writer.hpp"
#include "porosph/particles/particle_store.hpp"

namespace fs = std::filesystem;
using namespace porosph;

namespace {

/// A fresh, empty scratch folder named after the running test.
fs::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return test::fresh_directory(fs::path(POROSPH_BINARY_DIR) / "tests" / "unit" /
                               "test_output_scratch" /
                               (std::string(info->test_suite_name()) + "." + info->name()));
}

/// Lines of a text file, without their '\n'.
std::vector<std::string> read_lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

/// True if any entry of `dir` has ".tmp." in its name (a left-over temporary).
bool has_temp_file(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

/// Runs `f`, expects IoError, and returns its message.
template <class F>
std::string io_error_message(F f) {
  return test::message_of<IoError>(f, "no IoError thrown");
}

/// 17 particles, 12 fluid and 5 wall interleaved (slots 2, 5, 8, 11, 14 are walls), every
/// field a distinct known function of the slot k; ids are not the slots.
ParticleStore sample_store() {
  ParticleStore ps;
  for (int k = 0; k < 17; ++k) {
    const bool wall = k % 3 == 2 && k < 15;
    const Real n = (k % 2 != 0) ? 0.4 : 1.0;
    ps.push_back(VecD{{0.01 * k, 0.02 * k + 0.001}}, wall ? VecD{} : VecD{{1.0 * k, -0.5 * k}},
                 1e-4, wall ? ParticleKind::wall : ParticleKind::fluid, 1000 + 7 * k, n,
                 (k % 2 != 0) ? 3 : -1);
    ps.p.back() = 100.0 * k + 0.25;
    ps.rho.back() = 1000.0 + k;
    ps.surface.back() = (k % 5 == 0) ? 1 : 0;
    ps.div_u.back() = 1e-3 * k - 0.007;
  }
  return ps;
}

/// A parsed .vtp: the XML before the appended block and the raw bytes after its '_' marker.
struct Vtp {
  std::string xml;
  std::string blob;

  explicit Vtp(const fs::path& file) {
    const std::string all = test::read_file(file);
    const std::size_t tag = all.find("<AppendedData encoding=\"raw\">");
    const std::size_t mark = all.find('_', tag);
    if (tag == std::string::npos || mark == std::string::npos)
      throw std::runtime_error("no raw AppendedData in " + file.string());
    xml = all.substr(0, tag);
    blob = all.substr(mark + 1);
  }

  /// Value of attribute `key` in the element `elem` (which holds it).
  static std::string attr(const std::string& elem, const std::string& key) {
    const std::string k = " " + key + "=\"";
    const std::size_t b = elem.find(k);
    if (b == std::string::npos) return {};
    const std::size_t s = b + k.size();
    return elem.substr(s, elem.find('"', s) - s);
  }

  /// The DataArray element named `name`.
  [[nodiscard]] std::string element(const std::string& name) const {
    const std::size_t at = xml.find("Name=\"" + name + "\"");
    if (at == std::string::npos) return {};
    const std::size_t b = xml.rfind("<DataArray", at);
    return xml.substr(b, xml.find("/>", at) - b);
  }

  /// The values of array `name`, checking its declared type and component count.
  template <class T>
  std::vector<T> array(const std::string& name, const std::string& type, int comps) const {
    const std::string e = element(name);
    EXPECT_FALSE(e.empty()) << name;
    EXPECT_EQ(attr(e, "type"), type) << name;
    EXPECT_EQ(attr(e, "NumberOfComponents"), std::to_string(comps)) << name;
    EXPECT_EQ(attr(e, "format"), "appended") << name;
    const std::size_t off = std::stoull(attr(e, "offset"));
    std::uint64_t nbytes = 0;
    std::memcpy(&nbytes, blob.data() + off, sizeof nbytes);
    EXPECT_EQ(nbytes % sizeof(T), 0u) << name;
    EXPECT_LE(off + sizeof nbytes + nbytes, blob.size()) << name;
    std::vector<T> v(nbytes / sizeof(T));
    if (nbytes > 0) std::memcpy(v.data(), blob.data() + off + sizeof nbytes, nbytes);
    return v;
  }
};

/// Slots of kind `k` in store order, the order write_vtp keeps.
std::vector<std::size_t> slots_of(const ParticleStore& ps, ParticleKind k) {
  std::vector<std::size_t> s;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.kind[i] == k) s.push_back(i);
  return s;
}

constexpr double kTol = 1e-14;

/// Checks every array of `vtp` against the particles of kind `k` of `ps`.
void expect_matches(const Vtp& vtp, const ParticleStore& ps, ParticleKind k, double time) {
  const auto sel = slots_of(ps, k);
  const std::size_t np = sel.size();
  EXPECT_NE(vtp.xml.find("header_type=\"UInt64\""), std::string::npos);
  EXPECT_NE(vtp.xml.find("byte_order=\"LittleEndian\""), std::string::npos);
  EXPECT_NE(vtp.xml.find("NumberOfPoints=\"" + std::to_string(np) + "\""), std::string::npos);
  EXPECT_NE(vtp.xml.find("NumberOfVerts=\"" + std::to_string(np) + "\""), std::string::npos);

  const auto t = vtp.array<double>("TIME", "Float64", 1);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR(t[0], time, kTol);

  const auto pts = vtp.array<double>("Points", "Float64", 3);
  const auto vel = vtp.array<double>("velocity", "Float64", 3);
  const auto q = vtp.array<double>("superficial_velocity", "Float64", 3);
  const auto id = vtp.array<std::int64_t>("id", "Int64", 1);
  const auto p = vtp.array<double>("pressure", "Float64", 1);
  const auto rho = vtp.array<double>("density", "Float64", 1);
  const auto n = vtp.array<double>("porosity", "Float64", 1);
  const auto zone = vtp.array<std::int32_t>("zone", "Int32", 1);
  const auto surf = vtp.array<std::uint8_t>("surface", "UInt8", 1);
  const auto divu = vtp.array<double>("div_u", "Float64", 1);
  const auto kind = vtp.array<std::uint8_t>("kind", "UInt8", 1);
  ASSERT_EQ(pts.size(), 3 * np);
  ASSERT_EQ(vel.size(), 3 * np);
  ASSERT_EQ(q.size(), 3 * np);
  for (auto* a : {&p, &rho, &n, &divu}) ASSERT_EQ(a->size(), np);
  ASSERT_EQ(id.size(), np);
  ASSERT_EQ(zone.size(), np);
  ASSERT_EQ(surf.size(), np);
  ASSERT_EQ(kind.size(), np);

  for (std::size_t j = 0; j < np; ++j) {
    const std::size_t i = sel[j];
    for (int d = 0; d < 2; ++d) {
      EXPECT_NEAR(pts[3 * j + d], ps.r[i][d], kTol);
      EXPECT_NEAR(vel[3 * j + d], ps.u[i][d], kTol);
      EXPECT_NEAR(q[3 * j + d], ps.n[i] * ps.u[i][d], kTol);
    }
    EXPECT_NEAR(pts[3 * j + 2], 0.0, kTol);
    EXPECT_NEAR(vel[3 * j + 2], 0.0, kTol);
    EXPECT_NEAR(q[3 * j + 2], 0.0, kTol);
    EXPECT_EQ(id[j], ps.id[i]);
    EXPECT_NEAR(p[j], ps.p[i], kTol);
    EXPECT_NEAR(rho[j], ps.rho[i], kTol);
    EXPECT_NEAR(n[j], ps.n[i], kTol);
    EXPECT_NEAR(divu[j], ps.div_u[i], kTol);
    EXPECT_EQ(zone[j], ps.zone[i]);
    EXPECT_EQ(surf[j], ps.surface[i]);
    EXPECT_EQ(kind[j], static_cast<std::uint8_t>(ps.kind[i]));
  }

  const auto conn = vtp.array<std::int64_t>("connectivity", "Int64", 1);
  const auto offs = vtp.array<std::int64_t>("offsets", "Int64", 1);
  ASSERT_EQ(conn.size(), np);
  ASSERT_EQ(offs.size(), np);
  for (std::size_t j = 0; j < np; ++j) {
    EXPECT_EQ(conn[j], static_cast<std::int64_t>(j));
    EXPECT_EQ(offs[j], static_cast<std::int64_t>(j + 1));
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// write_vtp

TEST(VtkWriter, FluidSnapshotRoundTrips) {
  const fs::path dir = scratch_dir();
  const ParticleStore ps = sample_store();
  ASSERT_EQ(ps.count(ParticleKind::fluid), 12u);
  ASSERT_EQ(ps.count(ParticleKind::wall), 5u);
  write_vtp(dir / "fluid.vtp", ps, ParticleKind::fluid, 0.125);
  expect_matches(Vtp(dir / "fluid.vtp"), ps, ParticleKind::fluid, 0.125);
  EXPECT_FALSE(has_temp_file(dir));

  // A copy for checking by hand with VTK's reader (tests/python/check_vtk_readback.py
  // --vtp <file> --points 12).
  const fs::path sample = fs::path(POROSPH_BINARY_DIR) / "tests" / "unit" / "sample.vtp";
  ensure_directory(sample.parent_path());
  write_vtp(sample, ps, ParticleKind::fluid, 0.125);
}

TEST(VtkWriter, WallSnapshotHoldsOnlyWalls) {
  const fs::path dir = scratch_dir();
  const ParticleStore ps = sample_store();
  write_vtp(dir / "walls.vtp", ps, ParticleKind::wall, 0.0);
  expect_matches(Vtp(dir / "walls.vtp"), ps, ParticleKind::wall, 0.0);
}

TEST(VtkWriter, KindWithNoParticlesGivesAnEmptyValidFile) {
  const fs::path dir = scratch_dir();
  ParticleStore ps;
  ps.push_back(VecD{{0.5, 0.5}}, VecD{}, 1.0, ParticleKind::fluid, 1);
  write_vtp(dir / "walls.vtp", ps, ParticleKind::wall, 2.0);
  expect_matches(Vtp(dir / "walls.vtp"), ps, ParticleKind::wall, 2.0);
}

TEST(VtkWriter, OverwritesAnEarlierSnapshot) {
  const fs::path dir = scratch_dir();
  ParticleStore ps = sample_store();
  write_vtp(dir / "f.vtp", ps, ParticleKind::fluid, 0.0);
  ps.p[0] = -42.5;
  write_vtp(dir / "f.vtp", ps, ParticleKind::fluid, 1.0);
  expect_matches(Vtp(dir / "f.vtp"), ps, ParticleKind::fluid, 1.0);
}

TEST(VtkWriter, UnwritableDirectoryThrowsIoErrorNamingTheFile) {
  const fs::path dir = scratch_dir();
  write_file_atomic(dir / "blocker", "regular file");  // a file where a folder should be
  const fs::path target = dir / "blocker" / "fluid_000000.vtp";
  const std::string msg =
      io_error_message([&] { write_vtp(target, sample_store(), ParticleKind::fluid, 0.0); });
  EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("Not a directory"), std::string::npos) << msg;
  EXPECT_EQ(test::read_file(dir / "blocker"), "regular file");
  EXPECT_FALSE(has_temp_file(dir));
}

// ---------------------------------------------------------------------------------------------
// write_file_atomic, ensure_directory

TEST(AtomicFile, WritesAndReplacesWithoutLeavingTemporaries) {
  const fs::path dir = scratch_dir();
  const std::string binary("a\0b\nc", 5);
  write_file_atomic(dir / "x.bin", binary);
  EXPECT_EQ(test::read_file(dir / "x.bin"), binary);
  write_file_atomic(dir / "x.bin", "second");
  EXPECT_EQ(test::read_file(dir / "x.bin"), "second");
  write_file_atomic(dir / "x.bin", "");
  EXPECT_EQ(fs::file_size(dir / "x.bin"), 0u);
  EXPECT_FALSE(has_temp_file(dir));
}

TEST(AtomicFile, FailureLeavesExistingTargetUntouched) {
  // Root ignores permissions, so force the failure by putting a folder where the temporary
  // file must be created: open() fails before the target is touched.
  const fs::path dir = scratch_dir();
  const fs::path target = dir / "summary.json";
  write_file_atomic(target, "old content");
  fs::path tmp = target;
  tmp += ".tmp." + std::to_string(::getpid());
  fs::create_directory(tmp);
  const std::string msg = io_error_message([&] { write_file_atomic(target, "new content"); });
  EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
  EXPECT_EQ(test::read_file(target), "old content");
  fs::remove(tmp);
  EXPECT_FALSE(has_temp_file(dir));
}

TEST(AtomicFile, FailedRenameRemovesTheTemporary) {
  // The target is a non-empty folder: the temporary is written, the rename fails.
  const fs::path dir = scratch_dir();
  const fs::path target = dir / "out.csv";
  fs::create_directory(target);
  write_file_atomic(target / "inside", "kept");
  const std::string msg = io_error_message([&] { write_file_atomic(target, "bytes"); });
  EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("rename"), std::string::npos) << msg;
  EXPECT_EQ(test::read_file(target / "inside"), "kept");
  EXPECT_FALSE(has_temp_file(dir));
}

TEST(AtomicFile, MissingParentDirectoryThrows) {
  const fs::path dir = scratch_dir();
  const fs::path target = dir / "no_such_dir" / "a.txt";
  const std::string msg = io_error_message([&] { write_file_atomic(target, "x"); });
  EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir / "no_such_dir"));
}

TEST(AtomicFile, EnsureDirectoryCreatesNestedAndAcceptsExisting) {
  const fs::path dir = scratch_dir();
  ensure_directory(dir / "a" / "b" / "c");
  EXPECT_TRUE(fs::is_directory(dir / "a" / "b" / "c"));
  ensure_directory(dir / "a" / "b" / "c");  // already there: fine
  write_file_atomic(dir / "file", "x");
  for (const fs::path& bad : {dir / "file", dir / "file" / "sub"}) {
    const std::string msg = io_error_message([&] { ensure_directory(bad); });
    EXPECT_NE(msg.find("cannot create output directory"), std::string::npos) << msg;
    EXPECT_NE(msg.find(bad.string()), std::string::npos) << msg;
  }
}

// ---------------------------------------------------------------------------------------------
// PvdSeries

TEST(PvdSeries, WritesOneDataSetPerEntryAndResumes) {
  const fs::path dir = scratch_dir();
  const std::vector<double> times = {0.0, 0.1, 1.0 / 3.0, 2.5e-7};
  {
    PvdSeries pvd(dir / "particles.pvd");
    for (std::size_t k = 0; k < times.size(); ++k)
      pvd.add(times[k], "vtk/fluid_" + std::to_string(k) + ".vtp");
    EXPECT_EQ(pvd.entries().size(), times.size());
  }
  const std::string xml = test::read_file(dir / "particles.pvd");
  EXPECT_EQ(xml.rfind("<?xml version=\"1.0\"?>", 0), 0u);
  EXPECT_NE(xml.find("<VTKFile type=\"Collection\""), std::string::npos);
  std::size_t datasets = 0;
  for (std::size_t at = 0; (at = xml.find("<DataSet ", at)) != std::string::npos; ++at) ++datasets;
  EXPECT_EQ(datasets, times.size());
  EXPECT_LT(xml.find("<Collection>"), xml.find("<DataSet"));
  EXPECT_LT(xml.rfind("<DataSet"), xml.find("</Collection>"));
  EXPECT_LT(xml.find("</Collection>"), xml.find("</VTKFile>"));

  PvdSeries again = PvdSeries::resume(dir / "particles.pvd");
  ASSERT_EQ(again.entries().size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_DOUBLE_EQ(again.entries()[k].first, times[k]);
    EXPECT_EQ(again.entries()[k].second, "vtk/fluid_" + std::to_string(k) + ".vtp");
  }
  again.add(4.0, "vtk/fluid_4.vtp");
  EXPECT_EQ(PvdSeries::resume(dir / "particles.pvd").entries().size(), times.size() + 1);
  EXPECT_FALSE(has_temp_file(dir));
}

TEST(PvdSeries, EscapesPathsAndTruncatesForRestart) {
  const fs::path dir = scratch_dir();
  PvdSeries pvd(dir / "s.pvd");
  pvd.add(0.0, "a&b/\"q\"<1>.vtp");
  pvd.add(0.5, "b.vtp");
  pvd.add(1.0, "c.vtp");
  EXPECT_EQ(test::read_file(dir / "s.pvd").find("a&b"), std::string::npos);  // escaped on disk
  pvd.truncate_after(0.5);
  const PvdSeries back = PvdSeries::resume(dir / "s.pvd");
  ASSERT_EQ(back.entries().size(), 2u);
  EXPECT_EQ(back.entries()[0].second, "a&b/\"q\"<1>.vtp");
  EXPECT_DOUBLE_EQ(back.entries()[1].first, 0.5);
}

TEST(PvdSeries, ResumeOfMissingFileAndFailedAddThrow) {
  const fs::path dir = scratch_dir();
  const std::string msg = io_error_message([&] { (void)PvdSeries::resume(dir / "none.pvd"); });
  EXPECT_NE(msg.find("none.pvd"), std::string::npos) << msg;

  write_file_atomic(dir / "blocker", "x");
  PvdSeries pvd(dir / "blocker" / "p.pvd");
  const std::string add_msg = io_error_message([&] { pvd.add(0.0, "a.vtp"); });
  EXPECT_NE(add_msg.find("p.pvd"), std::string::npos) << add_msg;
  EXPECT_TRUE(pvd.entries().empty());  // memory agrees with the (unwritten) disk
}

// ---------------------------------------------------------------------------------------------
// CsvWriter

TEST(CsvWriter, HeaderRowsAndValuesRoundTrip) {
  const fs::path dir = scratch_dir();
  const fs::path file = dir / "timeseries.csv";
  const std::vector<std::vector<double>> rows = {
      {0.0, 1.0, -2.5}, {0.01, 1.0 / 3.0, 6.02214076e23}, {0.02, -1e-12, 123456789.0123}};
  CsvWriter csv(file, {"time", "kinetic_energy", "p_max"});
  EXPECT_EQ(read_lines(file).size(), 1u);  // header written at construction
  for (std::size_t k = 0; k < rows.size(); ++k) {
    csv.row(rows[k]);
    EXPECT_EQ(read_lines(file).size(), k + 2);  // complete after every row
  }
  EXPECT_EQ(csv.rows(), rows.size());

  const auto lines = read_lines(file);
  ASSERT_EQ(lines.size(), rows.size() + 1);
  EXPECT_EQ(lines[0], "time,kinetic_energy,p_max");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    std::istringstream s(lines[k + 1]);
    std::string cell;
    for (std::size_t c = 0; c < rows[k].size(); ++c) {
      ASSERT_TRUE(std::getline(s, cell, ',')) << lines[k + 1];
      // %.10g: ten significant digits, relative error below 5e-10.
      EXPECT_NEAR(std::stod(cell), rows[k][c], 1e-9 * std::abs(rows[k][c])) << cell;
    }
    EXPECT_FALSE(std::getline(s, cell, ',')) << "extra cell in " << lines[k + 1];
  }
  EXPECT_FALSE(has_temp_file(dir));
}

TEST(CsvWriter, ColumnCountMismatchThrowsAndAppendsNothing) {
  const fs::path dir = scratch_dir();
  const fs::path file = dir / "t.csv";
  CsvWriter csv(file, {"a", "b"});
  csv.row({1.0, 2.0});
  for (const std::vector<double>& bad : {std::vector<double>{1.0}, {1.0, 2.0, 3.0}}) {
    const std::string msg = io_error_message([&] { csv.row(bad); });
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
  }
  EXPECT_EQ(csv.rows(), 1u);
  EXPECT_EQ(read_lines(file), (std::vector<std::string>{"a,b", "1,2"}));
}

TEST(CsvWriter, FlushEveryBatchesAndDestructorFlushes) {
  const fs::path dir = scratch_dir();
  const fs::path file = dir / "t.csv";
  {
    CsvWriter csv(file, {"x"}, 3);
    csv.row({1.0});
    csv.row({2.0});
    EXPECT_EQ(read_lines(file).size(), 1u);  // still pending
    csv.row({3.0});
    EXPECT_EQ(read_lines(file).size(), 4u);
    csv.row({4.0});
    csv.close();
    EXPECT_EQ(read_lines(file).size(), 5u);
    csv.row({5.0});
  }  // destructor writes the pending fifth row
  EXPECT_EQ(read_lines(file), (std::vector<std::string>{"x", "1", "2", "3", "4", "5"}));
}

TEST(CsvWriter, BadPathOrHeaderThrowsAtConstruction) {
  const fs::path dir = scratch_dir();
  write_file_atomic(dir / "blocker", "x");
  const fs::path file = dir / "blocker" / "t.csv";
  const std::string msg = io_error_message([&] { CsvWriter csv(file, {"a"}); });
  EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
  EXPECT_THROW(CsvWriter(dir / "h.csv", {"a,b"}), IoError);
  EXPECT_THROW(CsvWriter(dir / "h.csv", {}), IoError);
  EXPECT_THROW(CsvWriter(dir / "h.csv", {"a"}, 0), IoError);
}
