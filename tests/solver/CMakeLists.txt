# Solver unit tests. One block per test binary.

# The fixed-point scalar: rounding, saturation, Eigen, elementary functions (issue 13).
forgetwin_add_test(NAME test_fixed_point SOURCES scalar/fixed_point_test.cpp LIBS ft_solver LABELS unit)

# Flow-stress laws (solver/materials/flow_stress.hpp): Johnson-Cook, Hensel-Spittel, Zener-Hollomon.
forgetwin_add_test(NAME test_flow_stress SOURCES materials/flow_stress_test.cpp LIBS ft_solver LABELS unit)

# Reference model: neighbour pairs, corrected gradients, kernels (issue 3).
forgetwin_add_test(NAME test_reference_model SOURCES core/reference_model_test.cpp LIBS ft_solver LABELS unit)

# The total-Lagrangian solver: conservation, energy, oscillating plate, axisymmetry (issue 3).
forgetwin_add_test(NAME test_tlsph SOURCES explicit/tlsph_test.cpp LIBS ft_solver LABELS verification)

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
add_subdirectory(calculix)

# The implicit model against the CalculiX reference tables (issue 12); the friction case is long.
forgetwin_add_test(NAME test_calculix_comparison SOURCES implicit/calculix_comparison_test.cpp
  LIBS ft_solver ft_calculix_reference LABELS verification)
