#include "tests/solver/calculix/upsetting_deck.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace forgetwin::calculix {
namespace {

[[noreturn]] void Bad(const char* field, double value, const char* why) {
  std::ostringstream os;
  os.precision(17);
  os << "UpsettingDeck." << field << " = " << value << ": " << why;
  throw std::invalid_argument(os.str());
}

void Validate(const UpsettingDeck& d) {
  auto positive = [](const char* field, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) Bad(field, v, "must be positive and finite");
  };
  positive("radius_m", d.radius_m);
  positive("height_m", d.height_m);
  positive("youngs_modulus_Pa", d.youngs_modulus_Pa);
  positive("yield_stress_Pa", d.yield_stress_Pa);
  positive("die_thickness_m", d.die_thickness_m);
  positive("min_increment_fraction", d.min_increment_fraction);
  positive("axis_offset_m", d.axis_offset_m);
  positive("die_axis_offset_m", d.die_axis_offset_m);
  if (!(d.axis_offset_m < 1e-3 * d.radius_m / d.elements_across_radius))
    Bad("axis_offset_m", d.axis_offset_m, "must be below 1e-3 of the radial element size");
  if (!(d.die_axis_offset_m < 0.05 * d.radius_m / d.elements_across_radius))
    Bad("die_axis_offset_m", d.die_axis_offset_m, "must be below 0.05 of the radial element size");
  if (!(d.poisson_ratio > -1.0 && d.poisson_ratio < 0.5))
    Bad("poisson_ratio", d.poisson_ratio, "must lie in (-1, 0.5)");
  if (!(d.friction_coefficient >= 0.0) || !std::isfinite(d.friction_coefficient))
    Bad("friction_coefficient", d.friction_coefficient, "must be >= 0 and finite");
  if (!(d.reduction > 0.0 && d.reduction < 0.8))
    Bad("reduction", d.reduction, "must lie in (0, 0.8)");
  if (d.elements_across_radius < 1)
    Bad("elements_across_radius", d.elements_across_radius, "must be at least 1");
  if (d.elements_along_half_height < 1)
    Bad("elements_along_half_height", d.elements_along_half_height, "must be at least 1");
  if (d.increments < 1) Bad("increments", d.increments, "must be at least 1");
  if (d.die_elements < 1) Bad("die_elements", d.die_elements, "must be at least 1");
  if (!(d.die_width_factor > 1.0) || !std::isfinite(d.die_width_factor))
    Bad("die_width_factor", d.die_width_factor, "must exceed 1 (die wider than the billet)");
  positive("contact_stiffness_Pa_per_m", d.contact_stiffness_Pa_per_m);
  positive("stick_slope_Pa_per_m", d.stick_slope_Pa_per_m);
  positive("tension_at_large_clearance_Pa", d.tension_at_large_clearance_Pa);
  if (!(d.contact_gap_tolerance_m >= 0.0) || !std::isfinite(d.contact_gap_tolerance_m))
    Bad("contact_gap_tolerance_m", d.contact_gap_tolerance_m, "must be >= 0 and finite");
  if (!(d.min_increment_fraction <= 1.0 / d.increments))
    Bad("min_increment_fraction", d.min_increment_fraction, "must not exceed 1 / increments");
  if (d.billet_element != "CAX8R" && d.billet_element != "CAX8")
    throw std::invalid_argument("UpsettingDeck.billet_element = '" + d.billet_element +
                                "': must be CAX8R or CAX8");
  if (d.job_name.empty() || d.job_name.find_first_not_of(
                                "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-"
                                ".") != std::string::npos)
    throw std::invalid_argument("UpsettingDeck.job_name = '" + d.job_name +
                                "': must be non-empty [A-Za-z0-9_.-]");
}

// Billet node grid: (2 nr + 1) x (2 nz + 1) positions, serendipity (no element-centre nodes).
struct Grid {
  int nr, nz, ni, nj;
  explicit Grid(const UpsettingDeck& d)
      : nr(d.elements_across_radius),
        nz(d.elements_along_half_height),
        ni(2 * d.elements_across_radius + 1),
        nj(2 * d.elements_along_half_height + 1) {}
  bool Exists(int i, int j) const { return !(i % 2 == 1 && j % 2 == 1); }
  int Node(int i, int j) const { return j * ni + i + 1; }
  int MaxBilletNode() const { return ni * nj; }
  int Element(int a, int b) const { return b * nr + a + 1; }
  int BilletElements() const { return nr * nz; }
  int DieNode(int k, int top, int die_elements) const {
    return MaxBilletNode() + top * (die_elements + 1) + k + 1;
  }
};

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12e", v);
  return buf;
}

// Writes ids as comma-separated set lines (at most 16 a line, the ccx limit).
void WriteIds(std::ostringstream& os, const std::vector<int>& ids) {
  for (std::size_t k = 0; k < ids.size(); ++k) {
    os << ids[k];
    os << ((k + 1) % 16 == 0 || k + 1 == ids.size() ? "\n" : ", ");
  }
}

}  // namespace

UpsettingMesh DescribeUpsettingMesh(const UpsettingDeck& d) {
  Validate(d);
  const Grid g(d);
  UpsettingMesh m;
  m.billet_nodes = g.ni * g.nj - g.nr * g.nz;
  m.billet_elements = g.BilletElements();
  m.die_nodes = 2 * (d.die_elements + 1);
  m.die_elements = d.die_elements;
  m.die_stroke_m = 0.5 * d.reduction * d.height_m;
  m.contact_stiffness_Pa_per_m = d.contact_stiffness_Pa_per_m;
  m.stick_slope_Pa_per_m = d.stick_slope_Pa_per_m;
  return m;
}

std::string WriteUpsettingDeck(const UpsettingDeck& d) {
  const UpsettingMesh mesh = DescribeUpsettingMesh(d);  // validates
  const Grid g(d);
  const double half = 0.5 * d.height_m;
  const double dr = d.radius_m / (2.0 * g.nr);
  const double dz = half / (2.0 * g.nz);
  const double die_width = d.die_width_factor * d.radius_m;
  std::ostringstream os;
  os << "** ForgeTwin CalculiX reference: axisymmetric upsetting, half model (generated by\n"
        "** tests/solver/calculix/upsetting_deck.cpp). SI units. x = r, y = z; mid-height at y = "
        "0.\n"
     << "** R0 = " << Num(d.radius_m) << " m, H0 = " << Num(d.height_m)
     << " m, reduction = " << Num(d.reduction) << ", mu = " << Num(d.friction_coefficient)
     << "\n** mesh " << g.nr << " x " << g.nz << " " << d.billet_element << ", "
     << mesh.billet_nodes << " billet nodes; die " << d.die_elements
     << " CAX4 (rigid: all nodes prescribed)\n";
  os << "*HEADING\nForgeTwin upsetting reference\n";

  // Nodes.
  os << "*NODE, NSET=NBILLET\n";
  for (int j = 0; j < g.nj; ++j)
    for (int i = 0; i < g.ni; ++i)
      if (g.Exists(i, j))
        os << g.Node(i, j) << ", " << Num(i == 0 ? d.axis_offset_m : i * dr) << ", " << Num(j * dz)
           << "\n";
  os << "*NODE, NSET=NDIE\n";
  for (int top = 0; top < 2; ++top)
    for (int k = 0; k <= d.die_elements; ++k)
      os << g.DieNode(k, top, d.die_elements) << ", "
         << Num(k == 0 ? d.die_axis_offset_m : k * die_width / d.die_elements) << ", "
         << Num(half + top * d.die_thickness_m) << "\n";

  // Elements.
  os << "*ELEMENT, TYPE=" << d.billet_element << ", ELSET=EBILLET\n";
  for (int b = 0; b < g.nz; ++b)
    for (int a = 0; a < g.nr; ++a) {
      const int i0 = 2 * a, j0 = 2 * b;
      os << g.Element(a, b) << ", " << g.Node(i0, j0) << ", " << g.Node(i0 + 2, j0) << ", "
         << g.Node(i0 + 2, j0 + 2) << ", " << g.Node(i0, j0 + 2) << ", " << g.Node(i0 + 1, j0)
         << ", " << g.Node(i0 + 2, j0 + 1) << ", " << g.Node(i0 + 1, j0 + 2) << ", "
         << g.Node(i0, j0 + 1) << "\n";
    }
  os << "*ELEMENT, TYPE=CAX4, ELSET=EDIE\n";
  for (int k = 0; k < d.die_elements; ++k)
    os << g.BilletElements() + k + 1 << ", " << g.DieNode(k, 0, d.die_elements) << ", "
       << g.DieNode(k + 1, 0, d.die_elements) << ", " << g.DieNode(k + 1, 1, d.die_elements) << ", "
       << g.DieNode(k, 1, d.die_elements) << "\n";

  // Node and element sets.
  std::vector<int> axis, sym, surf;
  for (int j = 0; j < g.nj; ++j)
    axis.push_back(g.Node(0, j));
  for (int i = 0; i < g.ni; ++i)
    sym.push_back(g.Node(i, 0));
  for (int i = 0; i < g.ni; ++i)
    surf.push_back(g.Node(i, g.nj - 1));
  for (int j = g.nj - 2; j >= 0; --j)
    surf.push_back(g.Node(g.ni - 1, j));
  os << "*NSET, NSET=NAXIS\n";
  WriteIds(os, axis);
  os << "*NSET, NSET=NSYM\n";
  WriteIds(os, sym);
  os << "*NSET, NSET=NSURF\n";  // billet top face then free side, top down
  WriteIds(os, surf);
  os << "*ELSET, ELSET=ECENTRE\n" << g.Element(0, 0) << "\n";

  // Surfaces: slave = billet top (face S3 = nodes 3-4) and free side (S2 = nodes 2-3); master =
  // the die's lower face (S1 = nodes 1-2), whose outward normal points down onto the billet.
  os << "*SURFACE, NAME=SBILLET, TYPE=ELEMENT\n";
  for (int a = 0; a < g.nr; ++a)
    os << g.Element(a, g.nz - 1) << ", S3\n";
  for (int b = g.nz - 1; b >= 0; --b)
    os << g.Element(g.nr - 1, b) << ", S2\n";
  os << "*SURFACE, NAME=SDIE, TYPE=ELEMENT\n";
  for (int k = 0; k < d.die_elements; ++k)
    os << g.BilletElements() + k + 1 << ", S1\n";

  // Materials and sections.
  os << "*MATERIAL, NAME=BILLET\n*ELASTIC\n"
     << Num(d.youngs_modulus_Pa) << ", " << Num(d.poisson_ratio) << "\n"
     << "*PLASTIC\n"
     << Num(d.yield_stress_Pa) << ", 0.0\n";
  os << "** The die's nodes are all prescribed, so its stiffness never enters the answer.\n"
     << "*MATERIAL, NAME=DIE\n*ELASTIC\n"
     << Num(10.0 * d.youngs_modulus_Pa) << ", 0.3\n";
  os << "*SOLID SECTION, ELSET=EBILLET, MATERIAL=BILLET\n"
     << "*SOLID SECTION, ELSET=EDIE, MATERIAL=DIE\n";

  // Contact: penalty, surface to surface, Coulomb friction.
  os << "*CONTACT PAIR, INTERACTION=DIECONTACT, TYPE="
     << (d.node_to_surface ? "NODE TO SURFACE" : "SURFACE TO SURFACE") << "\nSBILLET, SDIE\n";
  os << "*SURFACE INTERACTION, NAME=DIECONTACT\n"
     << "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n"
     << Num(mesh.contact_stiffness_Pa_per_m) << ", " << Num(d.tension_at_large_clearance_Pa)
     << "\n";
  if (d.friction_coefficient > 0.0)
    os << "*FRICTION\n"
       << Num(d.friction_coefficient) << ", " << Num(mesh.stick_slope_Pa_per_m) << "\n";
  else
    os << "** frictionless: no friction card\n";

  // Fixed boundary conditions.
  os << "*BOUNDARY\nNAXIS, 1, 1\nNSYM, 2, 2\nNDIE, 1, 1\n";

  // The step.
  const double dt = 1.0 / d.increments;
  os << "*TIME POINTS, NAME=TOUT, GENERATE\n" << Num(dt) << ", 1.0, " << Num(dt) << "\n";
  os << "*STEP, NLGEOM, INC=" << std::max(1000, 20 * d.increments) << "\n"
     << "*STATIC\n"
     << Num(dt) << ", 1.0, " << Num(d.min_increment_fraction) << ", " << Num(dt) << "\n";
  os << "** die stroke (half model) = reduction * H0 / 2\n"
     << "*BOUNDARY\nNDIE, 2, 2, " << Num(-mesh.die_stroke_m) << "\n";
  // Output at the time points k / increments only (ccx ends an increment on each of them).
  const char* tp = ", TIME POINTS=TOUT";
  os << "*NODE PRINT, NSET=NDIE, TOTALS=ONLY" << tp << "\nRF\n";
  os << "*NODE PRINT, NSET=NSURF" << tp << "\nU\n";
  os << "*EL PRINT, ELSET=ECENTRE" << tp << "\nPEEQ\n";
  os << "*EL PRINT, ELSET=ECENTRE" << tp << "\nCOORD\n";
  os << "*END STEP\n";
  return os.str();
}

namespace {

struct DatFrame {
  bool has_force = false, has_u = false, has_peeq = false, has_coord = false;
  double force_y = 0.0;
  std::map<int, std::pair<double, double>> u;      // node -> (u_r, u_z)
  std::map<int, double> peeq;                      // integration point -> PEEQ (element ECENTRE)
  std::map<int, std::pair<double, double>> coord;  // integration point -> (x, y)
};

std::vector<double> Numbers(const std::string& line) {
  std::vector<double> v;
  std::istringstream is(line);
  std::string tok;
  while (is >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') return {};
    v.push_back(x);
  }
  return v;
}

}  // namespace

UpsettingResult ParseUpsettingDat(const UpsettingDeck& d, const std::string& dat_text) {
  const UpsettingMesh mesh = DescribeUpsettingMesh(d);
  const Grid g(d);
  std::map<double, DatFrame> frames;
  enum class Block { kNone, kForce, kU, kPeeq, kCoord } block = Block::kNone;
  DatFrame* frame = nullptr;
  std::istringstream in(dat_text);
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find("and time");
    if (at != std::string::npos && line.find("for set") != std::string::npos) {
      const double time = std::strtod(line.c_str() + at + 8, nullptr);
      frame = &frames[time];
      if (line.find("total force") != std::string::npos && line.find("NDIE") != std::string::npos)
        block = Block::kForce;
      else if (line.find("displacements") != std::string::npos &&
               line.find("NSURF") != std::string::npos)
        block = Block::kU;
      else if (line.find("equivalent plastic strain") != std::string::npos)
        block = Block::kPeeq;
      else if (line.find("global coordinates") != std::string::npos)
        block = Block::kCoord;
      else
        block = Block::kNone;
      continue;
    }
    if (block == Block::kNone || frame == nullptr) continue;
    const std::vector<double> v = Numbers(line);
    if (v.empty()) continue;
    switch (block) {
      case Block::kForce:
        if (v.size() == 3) {
          frame->force_y = v[1];
          frame->has_force = true;
        }
        break;
      case Block::kU:
        if (v.size() == 4) {
          frame->u[static_cast<int>(v[0])] = {v[1], v[2]};
          frame->has_u = true;
        }
        break;
      case Block::kPeeq:
        if (v.size() == 3 && static_cast<int>(v[0]) == 1) {
          frame->peeq[static_cast<int>(v[1])] = v[2];
          frame->has_peeq = true;
        }
        break;
      case Block::kCoord:
        if (v.size() == 5 && static_cast<int>(v[0]) == 1) {
          frame->coord[static_cast<int>(v[1])] = {v[2], v[3]};
          frame->has_coord = true;
        }
        break;
      case Block::kNone:
        break;
    }
  }

  const double half = 0.5 * d.height_m;
  const double dr = d.radius_m / (2.0 * g.nr);
  const double dz = half / (2.0 * g.nz);
  const std::size_t surface_nodes = static_cast<std::size_t>(g.ni + g.nj - 1);
  UpsettingResult r;
  for (const auto& [time, f] : frames) {
    if (!(f.has_force && f.has_u && f.has_peeq && f.has_coord))
      throw std::runtime_error("ccx .dat: incomplete output at time " + std::to_string(time));
    if (f.u.size() != surface_nodes || f.coord.size() != f.peeq.size())
      throw std::runtime_error("ccx .dat: unexpected block sizes at time " + std::to_string(time));
    const double die_z = half - mesh.die_stroke_m * time;
    double contact = 0.0, barrel = 0.0;
    bool any_contact = false;
    for (const auto& [node, uv] : f.u) {
      const int i = (node - 1) % g.ni, j = (node - 1) / g.ni;
      const double rr = (i == 0 ? d.axis_offset_m : i * dr) + uv.first;
      const double zz = j * dz + uv.second;
      barrel = std::max(barrel, rr);
      if (die_z - zz <= d.contact_gap_tolerance_m) {
        any_contact = true;
        contact = std::max(contact, rr);
      }
    }
    if (!any_contact) contact = 0.0;
    // PEEQ at the integration point of the centre element nearest the billet centre (r = 0,
    // mid-height = model origin); ccx lists each point of the 2-degree wedge twice (+-theta).
    int best = -1;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (const auto& [ip, xy] : f.coord) {
      const double d2 = xy.first * xy.first + xy.second * xy.second;
      if (d2 < best_d2) {
        best_d2 = d2;
        best = ip;
      }
    }
    const auto peeq = f.peeq.find(best);
    if (peeq == f.peeq.end()) throw std::runtime_error("ccx .dat: PEEQ/COORD points differ");
    r.reduction.push_back(time * d.reduction);
    // ccx reports the reaction of an axisymmetric model for its 2-degree wedge: times 180.
    r.load_N.push_back(-f.force_y * 180.0);
    r.contact_radius_m.push_back(contact);
    r.barrel_radius_m.push_back(barrel);
    r.centre_plastic_strain.push_back(peeq->second);
  }
  return r;
}

namespace {

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

std::string LastLines(const std::string& text, std::size_t n) {
  std::deque<std::string> lines;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    lines.push_back(line);
    if (lines.size() > n) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines)
    out += l + "\n";
  return out;
}

}  // namespace

UpsettingResult RunUpsetting(const UpsettingDeck& d, const std::filesystem::path& work_dir) {
  const std::string deck_text = WriteUpsettingDeck(d);
  std::filesystem::create_directories(work_dir);
  const auto inp = work_dir / (d.job_name + ".inp");
  const auto dat = work_dir / (d.job_name + ".dat");
  const auto log = work_dir / (d.job_name + ".log");
  std::filesystem::remove(dat);
  std::filesystem::remove(log);
  {
    std::ofstream f(inp, std::ios::binary);
    f << deck_text;
    if (!f) throw std::runtime_error("cannot write " + inp.string());
  }
  const char* env_ccx = std::getenv("FORGETWIN_CCX");
  const std::string ccx = env_ccx != nullptr && *env_ccx != '\0' ? env_ccx : "ccx";
  const std::string cmd = "cd " + ShellQuote(work_dir.string()) +
                          " && OMP_NUM_THREADS=1 CCX_NPROC_STIFFNESS=1 CCX_NPROC_RESULTS=1 " +
                          ShellQuote(ccx) + " -i " + ShellQuote(d.job_name) + " > " +
                          ShellQuote(log.filename().string()) + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string log_text = ReadFile(log);
  const bool exited_ok = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  const bool finished = log_text.find("Job finished") != std::string::npos;
  if (!exited_ok || !finished) {
    std::ostringstream os;
    os << "ccx failed on " << inp.string() << " (status " << status
       << (finished ? "" : ", no 'Job finished'") << "); last lines of " << log.string() << ":\n"
       << LastLines(log_text, 15);
    throw std::runtime_error(os.str());
  }
  UpsettingResult r = ParseUpsettingDat(d, ReadFile(dat));
  if (r.reduction.empty() || std::abs(r.reduction.back() - d.reduction) > 1e-9 * d.reduction) {
    std::ostringstream os;
    os << "ccx did not complete the step: last converged reduction "
       << (r.reduction.empty() ? 0.0 : r.reduction.back()) << " of " << d.reduction
       << "; last lines of " << log.string() << ":\n"
       << LastLines(log_text, 15);
    throw std::runtime_error(os.str());
  }
  return r;
}

UpsettingSample SampleUpsetting(const UpsettingResult& r, double reduction) {
  const auto& x = r.reduction;
  if (x.empty() || reduction < x.front() - 1e-12 || reduction > x.back() + 1e-12) {
    std::ostringstream os;
    os << "SampleUpsetting: reduction " << reduction << " outside the converged range";
    throw std::out_of_range(os.str());
  }
  std::size_t k = 0;
  while (k + 1 < x.size() && x[k + 1] < reduction)
    ++k;
  std::size_t k1 = std::min(k + 1, x.size() - 1);
  double w = 0.0;
  if (k1 != k && x[k1] > x[k]) w = std::clamp((reduction - x[k]) / (x[k1] - x[k]), 0.0, 1.0);
  if (std::abs(reduction - x[k]) <= 1e-12) w = 0.0;
  auto lerp = [&](const std::vector<double>& v) { return v[k] + w * (v[k1] - v[k]); };
  return {reduction, lerp(r.load_N), lerp(r.contact_radius_m), lerp(r.barrel_radius_m),
          lerp(r.centre_plastic_strain)};
}

namespace {
constexpr const char* kCsvHeader =
    "reduction,load_N,contact_radius_m,barrel_radius_m,centre_plastic_strain";
}  // namespace

std::string FormatUpsettingCsv(const std::vector<UpsettingSample>& rows,
                               const std::vector<std::string>& comments) {
  std::ostringstream os;
  for (const auto& c : comments)
    os << "# " << c << "\n";
  os << kCsvHeader << "\n";
  char buf[256];
  for (const auto& r : rows) {
    std::snprintf(buf, sizeof buf, "%.2f,%.9e,%.9e,%.9e,%.9e\n", r.reduction, r.load_N,
                  r.contact_radius_m, r.barrel_radius_m, r.centre_plastic_strain);
    os << buf;
  }
  return os.str();
}

std::vector<UpsettingSample> ParseUpsettingCsv(const std::string& csv_text) {
  std::vector<UpsettingSample> rows;
  std::istringstream in(csv_text);
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != kCsvHeader) throw std::runtime_error("upsetting csv: bad header '" + line + "'");
      header = true;
      continue;
    }
    std::vector<double> v;
    std::stringstream ss(line);
    std::string tok;
    while (std::getline(ss, tok, ',')) {
      char* end = nullptr;
      v.push_back(std::strtod(tok.c_str(), &end));
      if (end == tok.c_str()) throw std::runtime_error("upsetting csv: bad row '" + line + "'");
    }
    if (v.size() != 5) throw std::runtime_error("upsetting csv: bad row '" + line + "'");
    rows.push_back({v[0], v[1], v[2], v[3], v[4]});
  }
  if (!header) throw std::runtime_error("upsetting csv: no header");
  return rows;
}

}  // namespace forgetwin::calculix
