# Solver unit tests. One block per test binary.

# The fixed-point scalar: rounding, saturation, Eigen, elementary functions (issue 13).
forgetwin_add_test(NAME test_fixed_point SOURCES scalar/fixed_point_test.cpp LIBS ft_solver LABELS unit)
# The committed flow laws converted to the fixed-point units against double (issue 13).
forgetwin_add_test(NAME test_fixed_flow_laws SOURCES scalar/fixed_flow_laws_test.cpp LIBS ft_case
  LABELS unit)
# The total-Lagrangian solver and the explicit press model in fixed point against double (issue 13).
forgetwin_add_test(NAME test_tlsph_fixed SOURCES explicit/tlsph_fixed_test.cpp LIBS ft_solver
  LABELS verification)
forgetwin_add_test(NAME test_press_model_fixed SOURCES press/press_model_fixed_test.cpp
  LIBS ft_solver LABELS verification)

# Flow-stress laws (solver/materials/flow_stress.hpp): Johnson-Cook, Hensel-Spittel, Zener-Hollomon.
forgetwin_add_test(NAME test_flow_stress SOURCES materials/flow_stress_test.cpp LIBS ft_solver LABELS unit)

# Reference model: neighbour pairs, corrected gradients, kernels (issue 3).
forgetwin_add_test(NAME test_reference_model SOURCES core/reference_model_test.cpp LIBS ft_solver LABELS unit)
# The lanes of the pair loops: width, sum order, padded slots, F against a plain sum (issue 18).
forgetwin_add_test(NAME test_lanes SOURCES core/lanes_test.cpp LIBS ft_solver LABELS unit)

# The total-Lagrangian solver: conservation, energy, oscillating plate, axisymmetry (issue 3).
forgetwin_add_test(NAME test_tlsph SOURCES explicit/tlsph_test.cpp LIBS ft_solver LABELS verification)
# Step() on a team of threads: the bits of one thread, reports, no allocation (issue 18).
forgetwin_add_test(NAME test_tlsph_threads SOURCES explicit/tlsph_threads_test.cpp LIBS ft_solver
  LABELS unit)

# The classical updated-Lagrangian solver beside the total-Lagrangian one: patch test, momentum,
# vibration against TL, capacities, determinism, tensile instability (issue 8).
forgetwin_add_test(NAME test_ulsph SOURCES explicit/ulsph_test.cpp LIBS ft_solver LABELS verification)

# Nearest-neighbour metrics of numerical fracture and clustering (issue 8).
forgetwin_add_test(NAME test_neighbour_metrics SOURCES core/neighbour_metrics_test.cpp LIBS ft_solver
  LABELS unit)

# J2 thermo-viscoplastic return mapping against the flow laws; adiabatic heating (issue 4).
forgetwin_add_test(NAME test_plasticity SOURCES materials/plasticity_test.cpp LIBS ft_solver LABELS verification)

# The press model: die loads, reset, allocation (issue 5).
forgetwin_add_test(NAME test_press_model SOURCES press/press_model_test.cpp LIBS ft_solver LABELS verification)

# --- sim (solver/sim): case files, VTK output, forge-sim end to end (issue 5) ---
forgetwin_add_test(NAME test_case SOURCES sim/case_test.cpp LIBS ft_case LABELS unit)
forgetwin_add_test(NAME test_vtk SOURCES sim/vtk_test.cpp LIBS ft_case LABELS unit)
forgetwin_add_test(NAME test_forge_sim SOURCES sim/forge_sim_test.cpp LIBS ft_case
  LABELS integration)
target_compile_definitions(test_forge_sim PRIVATE FORGE_SIM="$<TARGET_FILE:forge-sim>")
add_dependencies(test_forge_sim forge-sim)
# --- end sim ---

# Heat conduction with CVODE sub-stepping: closed forms, conservation, stiff case (issue 4).
forgetwin_add_test(NAME test_thermal SOURCES heat/thermal_test.cpp LIBS ft_solver LABELS verification)

# The implicit quasi-static press model: closed forms, against the explicit model, friction
# convergence, allocation and determinism (issue 12).
forgetwin_add_test(NAME test_quasi_static SOURCES implicit/quasi_static_test.cpp LIBS ft_solver
  LABELS verification)
# The supernodal LDL^T of the tangent against SimplicialLDLT: solutions, pivots, zero pivots, no
# allocation, bit repeatability (issue 12).
forgetwin_add_test(NAME test_supernodal_ldlt SOURCES implicit/supernodal_ldlt_test.cpp LIBS ft_solver
  LABELS unit)
add_subdirectory(calculix)

# The implicit model against the CalculiX reference tables (issue 12); the friction case is long.
forgetwin_add_test(NAME test_calculix_comparison SOURCES implicit/calculix_comparison_test.cpp
  LIBS ft_solver ft_calculix_reference LABELS verification)

# --- the fixed-point solver's bit identity across compilers and CPUs (issue 13) ---
# forge-fixed-golden needs only the solver's core and explicit sources and Eigen's headers; this
# build's and every variant of cmake/BitIdentityProbes.cmake must print
# tests/golden/fixed-point-table1.csv byte for byte.
set(FIXED_GOLDEN_SOURCES
  ${PROJECT_SOURCE_DIR}/tests/solver/scalar/fixed_golden_main.cpp
  ${PROJECT_SOURCE_DIR}/solver/core/reference_model.cpp
  ${PROJECT_SOURCE_DIR}/solver/core/thread_team.cpp
  ${PROJECT_SOURCE_DIR}/solver/explicit/tlsph.cpp)
set(FIXED_GOLDEN_FILE ${PROJECT_SOURCE_DIR}/tests/golden/fixed-point-table1.csv)
add_executable(forge-fixed-golden ${FIXED_GOLDEN_SOURCES})
target_include_directories(forge-fixed-golden PRIVATE ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(forge-fixed-golden PRIVATE Eigen3::Eigen Threads::Threads forgetwin_strict)
add_test(NAME fixed_golden_this_build COMMAND forge-fixed-golden --compare ${FIXED_GOLDEN_FILE})
set_tests_properties(fixed_golden_this_build PROPERTIES LABELS verification TIMEOUT 300)

if(NOT FORGETWIN_SANITIZE)
  get_target_property(FIXED_GOLDEN_EIGEN Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  file(GLOB_RECURSE FIXED_GOLDEN_HEADERS ${PROJECT_SOURCE_DIR}/solver/*.hpp)
  forgetwin_probe_variants(PROBE forge-fixed-golden SOURCES ${FIXED_GOLDEN_SOURCES}
    FLAGS -I${PROJECT_SOURCE_DIR} -isystem ${FIXED_GOLDEN_EIGEN}
    DEPENDS ${FIXED_GOLDEN_HEADERS} ${PROJECT_SOURCE_DIR}/tests/support/golden_text.hpp
    ARGS --compare ${FIXED_GOLDEN_FILE})
endif()
# --- end bit identity ---
