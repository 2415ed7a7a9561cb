// The CalculiX upsetting deck writer and .dat parser (tests/solver/calculix/upsetting_deck.hpp)
// without running ccx: mesh counts, material, friction, boundary conditions, the die stroke, bad
// input, and the parser on a hand-written .dat.
#include "tests/solver/calculix/upsetting_deck.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace forgetwin::calculix {
namespace {

// The data lines of the first card starting with `card` (up to the next card), comments skipped.
std::vector<std::string> CardLines(const std::string& deck, const std::string& card,
                                   int occurrence = 0) {
  std::istringstream in(deck);
  std::string line;
  std::vector<std::string> out;
  bool inside = false;
  int seen = -1;
  while (std::getline(in, line)) {
    if (line.rfind("**", 0) == 0) continue;
    if (!line.empty() && line[0] == '*') {
      if (inside) break;
      if (line.rfind(card, 0) == 0 && ++seen == occurrence) inside = true;
      continue;
    }
    if (inside) out.push_back(line);
  }
  return out;
}

std::vector<double> Fields(const std::string& line) {
  std::vector<double> v;
  std::stringstream ss(line);
  std::string tok;
  while (std::getline(ss, tok, ','))
    v.push_back(std::strtod(tok.c_str(), nullptr));
  return v;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}

TEST(UpsettingDeck, MeshCounts) {
  UpsettingDeck d;  // 16 x 16
  const std::string deck = WriteUpsettingDeck(d);
  const auto billet_nodes = CardLines(deck, "*NODE, NSET=NBILLET");
  const auto die_nodes = CardLines(deck, "*NODE, NSET=NDIE");
  const auto billet_elements = CardLines(deck, "*ELEMENT, TYPE=CAX8R");
  const auto die_elements = CardLines(deck, "*ELEMENT, TYPE=CAX4");
  EXPECT_EQ(billet_nodes.size(), 33u * 33u - 16u * 16u);
  EXPECT_EQ(billet_elements.size(), 256u);
  EXPECT_EQ(die_nodes.size(), 2u * (4u + 1u));
  EXPECT_EQ(die_elements.size(), 4u);
  for (const auto& e : billet_elements)
    EXPECT_EQ(Fields(e).size(), 9u) << e;
  for (const auto& e : die_elements)
    EXPECT_EQ(Fields(e).size(), 5u) << e;
  const UpsettingMesh m = DescribeUpsettingMesh(d);
  EXPECT_EQ(m.billet_nodes, 833);
  EXPECT_EQ(m.billet_elements, 256);

  d.elements_across_radius = 3;
  d.elements_along_half_height = 5;
  const std::string small = WriteUpsettingDeck(d);
  EXPECT_EQ(CardLines(small, "*NODE, NSET=NBILLET").size(), 7u * 11u - 15u);
  EXPECT_EQ(CardLines(small, "*ELEMENT, TYPE=CAX8R").size(), 15u);
  // Slave surface: 3 top faces (S3) and 5 side faces (S2); master: 4 die faces (S1).
  const auto slave = CardLines(small, "*SURFACE, NAME=SBILLET");
  EXPECT_EQ(slave.size(), 8u);
  EXPECT_EQ(Count(small, ", S3\n"), 3);
  EXPECT_EQ(Count(small, ", S2\n"), 5);
  EXPECT_EQ(CardLines(small, "*SURFACE, NAME=SDIE").size(), 4u);
}

TEST(UpsettingDeck, GeometryOfBilletAndDie) {
  UpsettingDeck d;
  d.elements_across_radius = 4;
  d.elements_along_half_height = 2;
  const std::string deck = WriteUpsettingDeck(d);
  double rmax = 0, zmax = 0, rmin = 1, zmin = 1;
  for (const auto& line : CardLines(deck, "*NODE, NSET=NBILLET")) {
    const auto f = Fields(line);
    rmax = std::max(rmax, f[1]);
    zmax = std::max(zmax, f[2]);
    rmin = std::min(rmin, f[1]);
    zmin = std::min(zmin, f[2]);
  }
  EXPECT_DOUBLE_EQ(rmax, d.radius_m);
  EXPECT_DOUBLE_EQ(zmax, 0.5 * d.height_m);  // half model
  EXPECT_DOUBLE_EQ(zmin, 0.0);               // mid-height symmetry plane
  EXPECT_DOUBLE_EQ(rmin, d.axis_offset_m);   // the axis pin-hole
  EXPECT_LT(rmin, 1e-6 * d.radius_m);
  double die_rmax = 0, die_zmin = 1;
  for (const auto& line : CardLines(deck, "*NODE, NSET=NDIE")) {
    const auto f = Fields(line);
    die_rmax = std::max(die_rmax, f[1]);
    die_zmin = std::min(die_zmin, f[2]);
  }
  EXPECT_DOUBLE_EQ(die_rmax, 2.0 * d.radius_m);  // die twice as wide as the billet
  EXPECT_DOUBLE_EQ(die_zmin, 0.5 * d.height_m);  // die face touches the billet top
}

TEST(UpsettingDeck, MaterialFrictionAndContact) {
  UpsettingDeck d;
  const std::string deck = WriteUpsettingDeck(d);
  const auto elastic = CardLines(deck, "*ELASTIC");  // first material: the billet
  ASSERT_EQ(elastic.size(), 1u);
  EXPECT_DOUBLE_EQ(Fields(elastic[0])[0], 70e9);
  EXPECT_DOUBLE_EQ(Fields(elastic[0])[1], 0.33);
  const auto plastic = CardLines(deck, "*PLASTIC");
  ASSERT_EQ(plastic.size(), 1u);  // one point: perfectly plastic
  EXPECT_DOUBLE_EQ(Fields(plastic[0])[0], 50e6);
  EXPECT_DOUBLE_EQ(Fields(plastic[0])[1], 0.0);
  EXPECT_NE(deck.find("*SOLID SECTION, ELSET=EBILLET, MATERIAL=BILLET"), std::string::npos);
  const auto friction = CardLines(deck, "*FRICTION");
  ASSERT_EQ(friction.size(), 1u);
  EXPECT_DOUBLE_EQ(Fields(friction[0])[0], 0.2);
  EXPECT_DOUBLE_EQ(Fields(friction[0])[1], d.stick_slope_Pa_per_m);
  const auto pair = CardLines(deck, "*CONTACT PAIR, INTERACTION=DIECONTACT, TYPE=NODE TO SURFACE");
  ASSERT_EQ(pair.size(), 1u);
  EXPECT_EQ(pair[0], "SBILLET, SDIE");  // slave = billet, master = die
  const auto behaviour = CardLines(deck, "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR");
  ASSERT_EQ(behaviour.size(), 1u);
  ASSERT_EQ(Fields(behaviour[0]).size(), 2u);
  EXPECT_DOUBLE_EQ(Fields(behaviour[0])[0], d.contact_stiffness_Pa_per_m);
  EXPECT_DOUBLE_EQ(Fields(behaviour[0])[1], d.tension_at_large_clearance_Pa);
  EXPECT_LT(d.tension_at_large_clearance_Pa, 1e-3 * d.yield_stress_Pa);

  UpsettingDeck s2s = d;
  s2s.node_to_surface = false;
  EXPECT_EQ(CardLines(WriteUpsettingDeck(s2s),
                      "*CONTACT PAIR, INTERACTION=DIECONTACT, TYPE=SURFACE TO SURFACE")
                .size(),
            1u);

  d.friction_coefficient = 0.0;
  const std::string frictionless = WriteUpsettingDeck(d);
  EXPECT_EQ(frictionless.find("*FRICTION"), std::string::npos);
  d.friction_coefficient = 0.35;
  EXPECT_DOUBLE_EQ(Fields(CardLines(WriteUpsettingDeck(d), "*FRICTION")[0])[0], 0.35);
}

TEST(UpsettingDeck, BoundaryConditionsAndStep) {
  UpsettingDeck d;
  d.elements_across_radius = 3;
  d.elements_along_half_height = 2;
  d.increments = 40;
  const std::string deck = WriteUpsettingDeck(d);
  const auto fixed = CardLines(deck, "*BOUNDARY", 0);
  ASSERT_EQ(fixed.size(), 3u);
  EXPECT_EQ(fixed[0], "NAXIS, 1, 1");  // u_r = 0 on the axis
  EXPECT_EQ(fixed[1], "NSYM, 2, 2");   // u_z = 0 on the mid-height plane
  EXPECT_EQ(fixed[2], "NDIE, 1, 1");   // rigid die: no radial motion
  const auto axis = CardLines(deck, "*NSET, NSET=NAXIS");
  const auto sym = CardLines(deck, "*NSET, NSET=NSYM");
  int axis_count = 0, sym_count = 0;
  for (const auto& l : axis)
    axis_count += static_cast<int>(Fields(l).size());
  for (const auto& l : sym)
    sym_count += static_cast<int>(Fields(l).size());
  EXPECT_EQ(axis_count, 2 * 2 + 1);
  EXPECT_EQ(sym_count, 2 * 3 + 1);

  EXPECT_NE(deck.find("*STEP, NLGEOM"), std::string::npos);
  const auto stat = CardLines(deck, "*STATIC");
  ASSERT_EQ(stat.size(), 1u);
  const auto inc = Fields(stat[0]);
  ASSERT_EQ(inc.size(), 4u);
  EXPECT_DOUBLE_EQ(inc[0], 1.0 / 40);  // initial increment
  EXPECT_DOUBLE_EQ(inc[1], 1.0);       // step time
  EXPECT_DOUBLE_EQ(inc[3], 1.0 / 40);  // maximum increment
  const auto moving = CardLines(deck, "*BOUNDARY", 1);
  ASSERT_EQ(moving.size(), 1u);
  const auto die = Fields(moving[0].substr(moving[0].find(',') + 1));
  ASSERT_EQ(die.size(), 3u);
  EXPECT_EQ(die[0], 2.0);
  EXPECT_EQ(die[1], 2.0);
  EXPECT_NEAR(die[2], -6.35e-3, 1e-15);  // half of 50 % of H0, downwards
  d.reduction = 0.3;
  const auto moving3 = CardLines(WriteUpsettingDeck(d), "*BOUNDARY", 1);
  EXPECT_NEAR(Fields(moving3[0].substr(moving3[0].find(',') + 1))[2], -0.15 * 25.4e-3, 1e-15);
  EXPECT_NEAR(DescribeUpsettingMesh(d).die_stroke_m, 0.15 * 25.4e-3, 1e-15);

  // The outputs the parser reads, at the time points k / increments.
  const auto tp = CardLines(deck, "*TIME POINTS, NAME=TOUT, GENERATE");
  ASSERT_EQ(tp.size(), 1u);
  EXPECT_DOUBLE_EQ(Fields(tp[0])[0], 1.0 / 40);
  EXPECT_DOUBLE_EQ(Fields(tp[0])[1], 1.0);
  EXPECT_DOUBLE_EQ(Fields(tp[0])[2], 1.0 / 40);
  EXPECT_NE(deck.find("*NODE PRINT, NSET=NDIE, TOTALS=ONLY, TIME POINTS=TOUT\nRF\n"),
            std::string::npos);
  EXPECT_NE(deck.find("*NODE PRINT, NSET=NSURF, TIME POINTS=TOUT\nU\n"), std::string::npos);
  EXPECT_NE(deck.find("*EL PRINT, ELSET=ECENTRE, TIME POINTS=TOUT\nPEEQ\n"), std::string::npos);
  EXPECT_NE(deck.find("*EL PRINT, ELSET=ECENTRE, TIME POINTS=TOUT\nCOORD\n"), std::string::npos);
}

void ExpectThrowNaming(const std::function<void(UpsettingDeck&)>& spoil, const std::string& field,
                       const std::string& value) {
  UpsettingDeck d;
  spoil(d);
  try {
    WriteUpsettingDeck(d);
    ADD_FAILURE() << "no throw for " << field;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(field), std::string::npos) << what;
    EXPECT_NE(what.find(value), std::string::npos) << what;
  }
}

TEST(UpsettingDeck, BadInputThrowsNamingTheField) {
  ExpectThrowNaming([](UpsettingDeck& d) { d.radius_m = 0.0; }, "radius_m", "= 0");
  ExpectThrowNaming([](UpsettingDeck& d) { d.height_m = -1.0; }, "height_m", "-1");
  ExpectThrowNaming([](UpsettingDeck& d) { d.youngs_modulus_Pa = 0.0; }, "youngs_modulus_Pa",
                    "= 0");
  ExpectThrowNaming([](UpsettingDeck& d) { d.yield_stress_Pa = -5.0; }, "yield_stress_Pa", "-5");
  ExpectThrowNaming([](UpsettingDeck& d) { d.poisson_ratio = 0.5; }, "poisson_ratio", "0.5");
  ExpectThrowNaming([](UpsettingDeck& d) { d.friction_coefficient = -0.1; }, "friction_coefficient",
                    "-0.1");
  ExpectThrowNaming([](UpsettingDeck& d) { d.reduction = 0.0; }, "reduction", "= 0");
  ExpectThrowNaming([](UpsettingDeck& d) { d.reduction = 0.8; }, "reduction", "0.8");
  ExpectThrowNaming([](UpsettingDeck& d) { d.reduction = -0.2; }, "reduction", "-0.2");
  ExpectThrowNaming([](UpsettingDeck& d) { d.elements_across_radius = 0; },
                    "elements_across_radius", "= 0");
  ExpectThrowNaming([](UpsettingDeck& d) { d.elements_along_half_height = -3; },
                    "elements_along_half_height", "-3");
  ExpectThrowNaming([](UpsettingDeck& d) { d.increments = 0; }, "increments", "= 0");
  ExpectThrowNaming([](UpsettingDeck& d) { d.die_width_factor = 0.9; }, "die_width_factor", "0.9");
  ExpectThrowNaming([](UpsettingDeck& d) { d.contact_stiffness_Pa_per_m = 0.0; },
                    "contact_stiffness_Pa_per_m", "= 0");
  ExpectThrowNaming([](UpsettingDeck& d) { d.radius_m = std::nan(""); }, "radius_m", "nan");
  ExpectThrowNaming([](UpsettingDeck& d) { d.billet_element = "CAX4"; }, "billet_element", "CAX4");
  UpsettingDeck ok;
  ok.friction_coefficient = 0.0;  // frictionless is valid
  EXPECT_NO_THROW(WriteUpsettingDeck(ok));
  ok.job_name = "bad name";
  EXPECT_THROW(WriteUpsettingDeck(ok), std::invalid_argument);
}

// A hand-written .dat of a 1 x 1 mesh in the layout ccx 2.20 prints: billet nodes 1..9 (no 5),
// NSURF = top row 7, 8, 9 then side 6, 3. Checks the 2-degree-wedge factor 180, the contact
// test, the barrel radius and the integration point chosen for the centre PEEQ.
TEST(UpsettingDeck, ParsesDatBlocks) {
  UpsettingDeck d;
  d.elements_across_radius = 1;
  d.elements_along_half_height = 1;
  d.reduction = 0.2;
  d.increments = 2;
  const double half = 0.5 * d.height_m;  // 12.7e-3
  const double stroke = 0.1 * d.height_m;
  auto frame = [&](double t, double uz_top, double ur_edge, double ur_side, double peeq_near) {
    char buf[4096];
    const double die = -stroke * t;
    std::snprintf(buf, sizeof buf,
                  "\n total force (fx,fy,fz) for set NDIE and time  %.7E\n\n"
                  "       1.0E-20 -%.6E  0.0E+00\n\n"
                  " displacements (vx,vy,vz) for set NSURF and time  %.7E\n\n"
                  "         7  0.000000E+00 %.6E  0.000000E+00\n"
                  "         8  1.000000E-04 %.6E  0.000000E+00\n"
                  "         9  %.6E %.6E  0.000000E+00\n"
                  "         6  %.6E -1.000000E-04  0.000000E+00\n"
                  "         3  1.000000E-04  0.000000E+00  0.000000E+00\n\n"
                  " equivalent plastic strain (elem, integ.pnt.,pe)for set ECENTRE and time  "
                  "%.7E\n\n"
                  "         1   1  %.6E\n         1   2  9.000000E-01\n\n"
                  " global coordinates (elem, integ.pnt.,x,y,z) for set ECENTRE and time  %.7E\n\n"
                  "         1   1  2.000000E-03  2.000000E-03 -1.0E-05\n"
                  "         1   2  9.000000E-03  2.000000E-03 -1.0E-05\n",
                  t, 100.0 * t, t, die, die, ur_edge, die - uz_top, ur_side, t, peeq_near, t);
    return std::string(buf);
  };
  // At t = 0.5 the edge node 9 sits 1e-5 m below the die (not in contact); at t = 1 it touches.
  const std::string dat = frame(0.5, 1e-5, 2e-4, 3e-4, 0.1) + frame(1.0, 0.0, 5e-4, 4e-4, 0.2);
  const UpsettingResult r = ParseUpsettingDat(d, dat);
  ASSERT_EQ(r.reduction.size(), 2u);
  EXPECT_DOUBLE_EQ(r.reduction[0], 0.1);
  EXPECT_DOUBLE_EQ(r.reduction[1], 0.2);
  EXPECT_NEAR(r.load_N[0], 50.0 * 180.0, 1e-9);  // 2-degree wedge times 180
  EXPECT_NEAR(r.load_N[1], 100.0 * 180.0, 1e-9);
  const double r8 = 0.5 * d.radius_m + 1e-4;
  EXPECT_NEAR(r.contact_radius_m[0], r8, 1e-12);                 // node 9 off the die
  EXPECT_NEAR(r.contact_radius_m[1], d.radius_m + 5e-4, 1e-12);  // node 9 on it
  EXPECT_NEAR(r.barrel_radius_m[0], d.radius_m + 3e-4, 1e-12);   // side node 6 outermost
  EXPECT_NEAR(r.barrel_radius_m[1], d.radius_m + 5e-4, 1e-12);
  EXPECT_DOUBLE_EQ(r.centre_plastic_strain[0], 0.1);  // point 1 is the nearer to the centre
  EXPECT_DOUBLE_EQ(r.centre_plastic_strain[1], 0.2);
  (void)half;

  const UpsettingSample s = SampleUpsetting(r, 0.15);
  EXPECT_NEAR(s.load_N, 75.0 * 180.0, 1e-9);
  EXPECT_NEAR(s.centre_plastic_strain, 0.15, 1e-12);
  EXPECT_THROW(SampleUpsetting(r, 0.25), std::out_of_range);

  EXPECT_THROW(ParseUpsettingDat(d, frame(0.5, 0, 0, 0, 0).substr(0, 200)), std::runtime_error);
}

}  // namespace
}  // namespace forgetwin::calculix
