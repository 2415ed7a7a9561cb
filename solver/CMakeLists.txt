# solver/: the pure SPH library. No LCM, no clock, no file I/O, no globals. Grouped by concern:
#   core/       scalar types, kernels, reference particles and the reference model (neighbour
#               pairs, corrected gradients), whole-body sums, neighbour metrics, the cell list
#   materials/  elastic laws, J2 thermo-viscoplasticity, flow-stress laws
#   explicit/   the explicit solvers: total-Lagrangian (the seed's) and updated-Lagrangian
#   implicit/   the implicit quasi-static integrator of the total-Lagrangian model (issue 12)
#   contact/    flat rigid dies: symmetry planes, penalty, Coulomb friction
#   heat/       conduction with CVODE, die contact and convection
#   press/      the press model: billet, dies, heat and one of the integrators
#   scalar/     the fixed-point scalar, its elementary functions and its unit boundary
#   sim/        case files and the forge-sim program
add_library(ft_solver STATIC
  core/reference_model.cpp
  core/thread_team.cpp
  explicit/tlsph.cpp
  explicit/ulsph.cpp
  implicit/quasi_static.cpp
  implicit/supernodal_ldlt.cpp
  heat/thermal.cpp
  press/press_model.cpp
  scalar/model_units.cpp)
target_include_directories(ft_solver PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(ft_solver PUBLIC Eigen3::Eigen SUNDIALS::cvode Threads::Threads forgetwin_strict)
add_subdirectory(sim)
