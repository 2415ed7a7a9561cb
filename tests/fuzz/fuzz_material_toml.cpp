// libFuzzer target (issue 17): the material readers (solver/sim/material_toml.hpp) on arbitrary
// TOML text: the [material.flow_law] table and the [material.flow_stress_band]. Bad content must
// end in a std::runtime_error (MaterialTomlError) or std::invalid_argument with a message. A law
// that reads is evaluated at a few strains, rates and temperatures of a hot forging, and a band
// at a few strains: they must not crash or trip a sanitizer (any value, NaN included, is theirs to
// give for states outside the calibration).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "solver/materials/flow_stress.hpp"
#include "solver/sim/material_toml.hpp"

namespace {

void Evaluate(const forgetwin::solver::FlowLaw<double>& law) {
  volatile double sink = 0;
  for (const double strain : {0.0, 0.05, 0.5, 2.0}) {
    for (const double rate : {0.0, 1e-3, 0.1, 10.0}) {
      for (const double temperature : {293.15, 673.15, 900.0}) {
        sink = sink + forgetwin::solver::Evaluate(law, strain, rate, temperature);
      }
    }
  }
}

void Check(const std::exception& e) {
  if (std::string(e.what()).empty()) std::abort();  // an error must say what is wrong
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    Evaluate(forgetwin::sim::ParseFlowLawToml(text, "fuzz.toml"));
  } catch (const std::runtime_error& e) {
    Check(e);
  } catch (const std::invalid_argument& e) {
    Check(e);
  }
  try {
    if (const auto band = forgetwin::sim::ParseFlowStressBandToml(text, "fuzz.toml")) {
      volatile double sink = 0;
      for (const double strain : {-1.0, 0.0, 0.3, 5.0})
        sink = sink + forgetwin::sim::RelativeSigmaAt(*band, strain);
    }
  } catch (const std::runtime_error& e) {
    Check(e);
  } catch (const std::invalid_argument& e) {
    Check(e);
  }
  return 0;
}
