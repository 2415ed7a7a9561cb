// VTK XML output (solver/sim/vtk.hpp) and the von Mises stress of the snapshots
// (solver/sim/simulation.hpp). The files are checked with a small XML reader written here: it
// accepts only well-formed XML (matched tags, quoted attributes), which is what ParaView needs.
#include "solver/sim/vtk.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/sim/simulation.hpp"

namespace forgetwin::sim {
namespace {

namespace fs = std::filesystem;

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::vector<Element> children;
  std::string text;

  std::vector<const Element*> All(const std::string& n) const {
    std::vector<const Element*> out;
    for (const Element& c : children) {
      if (c.name == n) out.push_back(&c);
    }
    return out;
  }
  const Element& One(const std::string& n) const {
    const auto all = All(n);
    if (all.size() != 1) throw std::runtime_error("expected one <" + n + "> in <" + name + ">");
    return *all.front();
  }
};

// A recursive-descent reader for the subset of XML that VTK files use: a <?xml?> prolog,
// elements with double-quoted attributes, text. Throws on anything malformed.
class XmlReader {
 public:
  explicit XmlReader(std::string text) : s_(std::move(text)) {}

  Element Document() {
    Skip();
    if (s_.compare(i_, 5, "<?xml") == 0) {
      i_ = s_.find("?>", i_);
      if (i_ == std::string::npos) Fail("unterminated prolog");
      i_ += 2;
    }
    Skip();
    Element root = ReadElement();
    Skip();
    if (i_ != s_.size()) Fail("text after the root element");
    return root;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error("XML: " + what + " at offset " + std::to_string(i_));
  }
  void Skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_])))
      ++i_;
  }
  std::string Name() {
    const std::size_t start = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' ||
                              s_[i_] == '-' || s_[i_] == ':')) {
      ++i_;
    }
    if (i_ == start) Fail("expected a name");
    return s_.substr(start, i_ - start);
  }
  void Expect(char c) {
    if (i_ >= s_.size() || s_[i_] != c) Fail(std::string("expected '") + c + "'");
    ++i_;
  }
  Element ReadElement() {
    Expect('<');
    Element e;
    e.name = Name();
    for (;;) {
      Skip();
      if (s_.compare(i_, 2, "/>") == 0) {
        i_ += 2;
        return e;
      }
      if (i_ < s_.size() && s_[i_] == '>') break;
      const std::string key = Name();
      Skip();
      Expect('=');
      Skip();
      Expect('"');
      const std::size_t end = s_.find('"', i_);
      if (end == std::string::npos) Fail("unterminated attribute");
      if (!e.attributes.emplace(key, s_.substr(i_, end - i_)).second) Fail("repeated attribute");
      i_ = end + 1;
    }
    Expect('>');
    for (;;) {
      const std::size_t lt = s_.find('<', i_);
      if (lt == std::string::npos) Fail("unterminated <" + e.name + ">");
      e.text += s_.substr(i_, lt - i_);
      i_ = lt;
      if (s_.compare(i_, 2, "</") == 0) {
        i_ += 2;
        if (Name() != e.name) Fail("mismatched closing tag of <" + e.name + ">");
        Skip();
        Expect('>');
        return e;
      }
      e.children.push_back(ReadElement());
    }
  }

  std::string s_;
  std::size_t i_ = 0;
};

Element ReadXml(const fs::path& path) {
  std::ostringstream text;
  text << std::ifstream(path).rdbuf();
  return XmlReader(text.str()).Document();
}

std::vector<double> Numbers(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> v;
  double x = 0;
  while (in >> x)
    v.push_back(x);
  if (!in.eof()) throw std::runtime_error("not a number in a DataArray");
  return v;
}

fs::path TempFile(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / "vtk_test";
  fs::create_directories(dir);
  return dir / name;
}

TEST(WriteVtu, WritesWellFormedXmlWithOnePointAndOneVertexCellPerParticle) {
  constexpr std::size_t n = 7;
  std::vector<std::array<double, 3>> points;
  PointField speed{"speed_m_per_s", 1, {}}, u{"displacement_m", 3, {}};
  for (std::size_t i = 0; i < n; ++i) {
    const double x = 1e-3 * static_cast<double>(i);
    points.push_back({x, 0.0, -x});
    speed.values.push_back(0.1 * static_cast<double>(i));
    u.values.insert(u.values.end(), {x, 2 * x, 3 * x});
  }
  const fs::path path = TempFile("points.vtu");
  WriteVtu(path, points, {speed, u});

  const Element root = ReadXml(path);
  EXPECT_EQ(root.name, "VTKFile");
  EXPECT_EQ(root.attributes.at("type"), "UnstructuredGrid");
  const Element& piece = root.One("UnstructuredGrid").One("Piece");
  EXPECT_EQ(piece.attributes.at("NumberOfPoints"), std::to_string(n));
  EXPECT_EQ(piece.attributes.at("NumberOfCells"), std::to_string(n));
  const Element& xyz = piece.One("Points").One("DataArray");
  EXPECT_EQ(xyz.attributes.at("NumberOfComponents"), "3");
  const std::vector<double> coordinates = Numbers(xyz.text);
  ASSERT_EQ(coordinates.size(), 3 * n);
  EXPECT_EQ(coordinates[3 * 5 + 2], points[5][2]);  // shortest round-trip text: exact
  const auto arrays = piece.One("PointData").All("DataArray");
  ASSERT_EQ(arrays.size(), 2u);
  EXPECT_EQ(arrays[0]->attributes.at("Name"), "speed_m_per_s");
  EXPECT_EQ(Numbers(arrays[0]->text).size(), n);
  EXPECT_EQ(arrays[1]->attributes.at("Name"), "displacement_m");
  EXPECT_EQ(Numbers(arrays[1]->text), u.values);
  std::map<std::string, std::vector<double>> cells;
  for (const Element* a : piece.One("Cells").All("DataArray")) {
    cells[a->attributes.at("Name")] = Numbers(a->text);
  }
  EXPECT_EQ(cells.at("connectivity").size(), n);
  EXPECT_EQ(cells.at("offsets").back(), static_cast<double>(n));
  EXPECT_EQ(cells.at("types"), std::vector<double>(n, 1.0));  // VTK_VERTEX
}

TEST(WriteVtu, RejectsAFieldOfTheWrongSize) {
  const std::vector<std::array<double, 3>> points(3, {0.0, 0.0, 0.0});
  EXPECT_THROW(WriteVtu(TempFile("bad.vtu"), points, {{"p", 1, {1.0, 2.0}}}), std::runtime_error);
}

TEST(PvdCollection, ListsTheSnapshotsWithTheirTimes) {
  PvdCollection pvd;
  pvd.Add(0.0, "particles/000000.vtu");
  pvd.Add(0.25, "particles/000001.vtu");
  const fs::path path = TempFile("series.pvd");
  pvd.Write(path);
  const Element root = ReadXml(path);
  EXPECT_EQ(root.attributes.at("type"), "Collection");
  const auto sets = root.One("Collection").All("DataSet");
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[1]->attributes.at("timestep"), "0.25");
  EXPECT_EQ(sets[1]->attributes.at("file"), "particles/000001.vtu");
}

TEST(VonMises, EqualsTheAxialStressInUniaxialTensionAndZeroUnderPressure) {
  // sigma = diag(s, 0, 0) on a stretched, sheared F: P = J sigma F^-T; von Mises = |s| to 1e-12
  // relative. A pressure gives 0 to 1e-12 of the pressure.
  solver::Mat3<double> F;
  F << 1.1, 0.05, 0.0, 0.02, 0.95, 0.01, 0.0, 0.03, 0.97;
  const double J = F.determinant();
  solver::Mat3<double> sigma = solver::Mat3<double>::Zero();
  sigma(0, 0) = -80e6;
  EXPECT_NEAR(VonMises(J * sigma * F.inverse().transpose(), F), 80e6, 80e6 * 1e-12);
  const solver::Mat3<double> pressure = -50e6 * solver::Mat3<double>::Identity();
  EXPECT_NEAR(VonMises(J * pressure * F.inverse().transpose(), F), 0.0, 50e6 * 1e-12);
}

}  // namespace
}  // namespace forgetwin::sim
