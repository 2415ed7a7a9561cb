# Solver unit tests. One block per test binary.

# Flow-stress laws (solver/flow_stress.hpp): Johnson-Cook, Hensel-Spittel, Zener-Hollomon.
forgetwin_add_test(NAME test_flow_stress SOURCES flow_stress_test.cpp LIBS ft_solver LABELS unit)

# Reference model: neighbour pairs, corrected gradients, kernels (issue 3).
forgetwin_add_test(NAME test_reference_model SOURCES reference_model_test.cpp LIBS ft_solver LABELS unit)

# The total-Lagrangian solver: conservation, energy, oscillating plate, axisymmetry (issue 3).
forgetwin_add_test(NAME test_tlsph SOURCES tlsph_test.cpp LIBS ft_solver LABELS verification)

# J2 thermo-viscoplastic return mapping against the flow laws; adiabatic heating (issue 4).
forgetwin_add_test(NAME test_plasticity SOURCES plasticity_test.cpp LIBS ft_solver LABELS verification)

# The press model: die loads, reset, allocation (issue 5).
forgetwin_add_test(NAME test_press_model SOURCES press_model_test.cpp LIBS ft_solver LABELS verification)
