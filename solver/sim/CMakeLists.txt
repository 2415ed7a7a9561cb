# solver/sim/: case files, outputs and the forge-sim program around the press model. File I/O
# and toml++ live here, beside the pure solver core (which builds and tests without them).
add_library(ft_case STATIC case.cpp material_toml.cpp simulation.cpp vtk.cpp)
target_include_directories(ft_case PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_case
  PUBLIC ft_solver forgetwin_strict
  PRIVATE tomlplusplus::tomlplusplus)

add_executable(forge-sim forge_sim_main.cpp)
target_link_libraries(forge-sim PRIVATE ft_case CLI11::CLI11)
