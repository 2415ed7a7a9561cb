# solver/: the pure SPH library (total-Lagrangian, and the classical updated-Lagrangian beside
# it). No LCM, no clock, no file I/O, no globals.
add_library(ft_solver STATIC
  reference_model.cpp
  implicit/quasi_static.cpp
  thermal.cpp
  tlsph.cpp
  ulsph.cpp
  press_model.cpp)
target_include_directories(ft_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_solver PUBLIC Eigen3::Eigen SUNDIALS::cvode forgetwin_strict)
add_subdirectory(sim)
