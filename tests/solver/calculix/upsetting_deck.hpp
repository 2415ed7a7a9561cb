// An independent finite-element reference for the press model: axisymmetric upsetting of a
// cylindrical billet between rough, flat, rigid dies, computed with CalculiX (ccx).
//
// The model is the upper half of the billet (mid-height symmetry plane at model z = 0, billet
// top at z = H0/2, axis r = 0 along model y; CalculiX axisymmetric elements take x = r, y = z).
// The billet is meshed with CAX8R (8-node quadratic, reduced 2x2 integration, which CalculiX
// expands into C3D20R, the element its manual recommends for nonlinear work): the fully
// integrated CAX8 (C3D20) locks mildly under isochoric plastic flow (0.15 to 0.5 % more load at
// 16 x 16, mu = 0.2) and stopped converging earlier (reduction 0.23 against 0.28 with
// surface-to-surface contact). The die is one row of CAX4 elements whose nodes are all prescribed
// (u_r = 0, u_z = -stroke), so it is rigid; its lower face is the master surface of a penalty
// contact whose slave surface is the billet's top face AND its free side, so that the side can
// fold onto the die. The die is wider than the billet (die_width_factor * R0) so that the folded
// side stays on it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace forgetwin::calculix {

struct UpsettingDeck {
  double radius_m = 12.7e-3;             // R0, initial billet radius
  double height_m = 25.4e-3;             // H0, initial FULL billet height (the model is H0/2)
  double youngs_modulus_Pa = 70e9;       // E
  double poisson_ratio = 0.33;           // nu, dimensionless
  double yield_stress_Pa = 50e6;         // constant flow stress (elastic-perfectly-plastic J2)
  double friction_coefficient = 0.2;     // Coulomb mu between die and billet; 0 = frictionless
  double reduction = 0.5;                // total height reduction (H0 - H) / H0, in (0, 0.8)
  int elements_across_radius = 16;       // billet CAX8R elements along r
  int elements_along_half_height = 16;   // billet CAX8R elements along z (half model)
  std::string billet_element = "CAX8R";  // CAX8R (reduced 2x2) or CAX8 (full 3x3 integration)
  int increments = 50;  // the step is split into this many equal increments (the maximum size);
                        // CalculiX may cut an increment back, never grow past 1/increments
  double min_increment_fraction = 1e-5;  // smallest increment CalculiX may cut back to, of step
  // Contact formulation. NODE TO SURFACE (slave nodes of the billet's top and side against the
  // die faces) is the default: SURFACE TO SURFACE (the formulation the CalculiX manual prefers)
  // agrees with it to 0.05 % in load before the side folds, but at 16 x 16 and finer it stops
  // converging ("too many cutbacks") once the top corner element folds onto the die (reduction
  // 0.28 to 0.30 at mu = 0.2), where node-to-surface carries on.
  bool node_to_surface = true;
  // Penalty contact, normal slope K [Pa/m]. 1e16 Pa/m lets the die penetrate 1.5e-8 m (6e-7 H0)
  // at 150 MPa and adds a compliance of E / (K H0 / 2) = 5.5e-4 to the elastic billet; 1e17 made
  // ccx diverge. Tangential stick slope lambda [Pa/m] of the penalty friction: 1e14 Pa/m allows
  // an elastic slip of 2e-7 m at 20 MPa shear; with 1e15 or 1e16 the 8 x 8 mesh does not get
  // through its first increment (the stick/slip state oscillates).
  double contact_stiffness_Pa_per_m = 1e16;
  double stick_slope_Pa_per_m = 1e14;
  // Node-to-surface only: ccx's linear law is smoothed, p = K g_n (1/2 + atan(g_n / eps) / pi)
  // with eps = pi sigma_inf / K, so a slave node near the die but off it is pulled with a tension
  // that tends to sigma_inf. ccx's default is E / 70000 (1 MPa here, 2 % of the yield stress!);
  // this keeps it at 1e-4 of the yield stress.
  double tension_at_large_clearance_Pa = 5e3;
  double die_width_factor = 2.0;  // die face spans r in [0, die_width_factor * R0]
  int die_elements = 4;           // CAX4 elements across the die (it is rigid, their count is moot)
  double die_thickness_m = 2.0e-3;  // thickness of the (rigid) die row, irrelevant to the answer
  // CalculiX 2.20 finds no contact on a face with a node exactly on the axis (the face is
  // degenerate once ccx expands CAX elements into 3D wedges: billet nodes there then penetrate the
  // die freely). So the billet's axis nodes sit at r = axis_offset_m (a pin-hole 1e-6 R0 across,
  // still held at u_r = 0), and the die face starts at r = die_axis_offset_m, well inside the
  // nearest slave integration point (about 0.1 R0 / elements_across_radius).
  double axis_offset_m = 1.0e-8;
  double die_axis_offset_m = 1.0e-6;
  // Gap tolerance [m] for "in contact": a slave (top or side) node is in contact when its gap to
  // the die face (current z of the die face minus current z of the node) is at most this. Loaded
  // nodes penetrate (gap about -1e-8 m); a node of the folding side can hover at a gap of 1e-7 to
  // 1e-6 m while its faces carry load, so the default is 1e-4 H0 = 2.54e-6 m.
  double contact_gap_tolerance_m = 2.54e-6;
  std::string job_name = "upsetting";  // ccx job: writes JOB.inp, reads JOB.dat
};

// The CalculiX input deck (.inp text) for `deck`. Throws std::invalid_argument naming the field and
// its value for bad input.
std::string WriteUpsettingDeck(const UpsettingDeck& deck);

// One entry per output time point: the deck asks ccx to print at the step times k / increments
// (k = 1..increments), and ccx ends an increment on each of them, cutting back in between as it
// needs; so reduction[k-1] = k * deck.reduction / increments.
struct UpsettingResult {
  std::vector<double> reduction;         // (H0 - H) / H0 of the full billet
  std::vector<double> load_N;            // total die force on the FULL 360-degree billet
  std::vector<double> contact_radius_m;  // largest current r of a top/side node on the die
  std::vector<double> barrel_radius_m;   // largest current r of any billet node
  std::vector<double>
      centre_plastic_strain;  // PEEQ at the integration point nearest r=0, mid-height
};

// Mesh facts of the deck (for tests and for the parser).
struct UpsettingMesh {
  int billet_nodes = 0;
  int billet_elements = 0;
  int die_nodes = 0;
  int die_elements = 0;
  double die_stroke_m = 0.0;  // prescribed downward displacement of the die (half model)
  double contact_stiffness_Pa_per_m = 0.0;
  double stick_slope_Pa_per_m = 0.0;
};
UpsettingMesh DescribeUpsettingMesh(const UpsettingDeck& deck);

// Parses the ccx .dat text of a job written by WriteUpsettingDeck. Throws std::runtime_error when
// the blocks it needs are missing or inconsistent.
UpsettingResult ParseUpsettingDat(const UpsettingDeck& deck, const std::string& dat_text);

// Writes the deck to work_dir/JOB.inp, runs `ccx -i JOB` there (stdout/stderr to JOB.log), checks
// the exit status and that ccx reported the job finished, and parses JOB.dat. Throws
// std::runtime_error with ccx's last lines on failure. The ccx program is $FORGETWIN_CCX if set,
// else `ccx` on PATH; it runs on one thread (OMP_NUM_THREADS=1, CCX_NPROC_STIFFNESS=1).
UpsettingResult RunUpsetting(const UpsettingDeck& deck, const std::filesystem::path& work_dir);

// Linear interpolation of `result` at `reduction` (which must lie within the converged range).
struct UpsettingSample {
  double reduction, load_N, contact_radius_m, barrel_radius_m, centre_plastic_strain;
};
UpsettingSample SampleUpsetting(const UpsettingResult& result, double reduction);

// Reference tables (tests/data/calculix/*.csv): '#' comment lines, then the header
// "reduction,load_N,contact_radius_m,barrel_radius_m,centre_plastic_strain", then one row a sample.
std::string FormatUpsettingCsv(const std::vector<UpsettingSample>& rows,
                               const std::vector<std::string>& comments);
std::vector<UpsettingSample> ParseUpsettingCsv(const std::string& csv_text);

}  // namespace forgetwin::calculix
