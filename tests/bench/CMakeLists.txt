# Google Benchmark programs. Each also runs once on a tiny size under the bench-smoke label.
forgetwin_add_benchmark(NAME bench_solver SOURCES solver_bench.cpp LIBS ft_solver
  SMOKE_ARGS --benchmark_filter=/2$ --benchmark_min_time=0.001)

# One HeatConduction::Advance() on the explicit and the CVODE path, axisymmetric and 3-D billet.
forgetwin_add_benchmark(NAME bench_thermal SOURCES thermal_bench.cpp LIBS ft_solver
  SMOKE_ARGS --benchmark_filter=/2 --benchmark_min_time=0.001)
