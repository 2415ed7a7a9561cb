# twin/: the live digital twin. ft_twin adapts press measurements to the press model and fills the
# twin's messages (no LCM transport, no clock, no I/O); ft_twin_node puts it on an LCM bus; the
# forge-twin program reads a case file and runs the node. replay/ builds on twin/, never the
# reverse.

# The press sample and its conversion to/from lcmt_press_measurement, header-only: usable without
# the CSV reader or the LCM transport.
add_library(ft_press_sample INTERFACE)
target_include_directories(ft_press_sample INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_press_sample INTERFACE ft_msgs)

# The channel names, alone: forge-monitor uses them without the solver.
add_library(ft_channels STATIC channels.cpp)
target_include_directories(ft_channels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_channels PRIVATE forgetwin_strict)

add_library(ft_twin STATIC
  input_validator.cpp
  ram_filter.cpp
  stroke_tracker.cpp
  field_sampler.cpp
  cycle_timing.cpp
  estimator.cpp
  twin_model.cpp
  twin_core.cpp)
target_include_directories(ft_twin PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_twin PUBLIC ft_solver ft_msgs ft_press_sample PRIVATE forgetwin_strict)

add_library(ft_twin_node STATIC twin_node.cpp checkpoint.cpp)
target_link_libraries(ft_twin_node PUBLIC ft_twin ft_channels lcm_transport PRIVATE forgetwin_strict)

add_executable(forge-twin forge_twin_main.cpp)
target_link_libraries(forge-twin PRIVATE ft_twin_node ft_case CLI11::CLI11 forgetwin_strict)
