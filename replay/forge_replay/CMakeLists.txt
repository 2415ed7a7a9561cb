# replay/forge_replay: forge-replay, the offline accuracy check (issue 7). ft_replay replays a
# press log through the twin's own core (twin/) and writes predictions, accuracy and the report;
# the program adds the command line and the wall clock.
add_library(ft_replay STATIC
  replay_run.cpp
  replay_lcm.cpp
  accuracy.cpp
  outputs.cpp
  report_svg.cpp
  forge_replay.cpp)
target_include_directories(ft_replay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_replay
  PUBLIC ft_twin ft_presslog ft_msgs ft_case
  PRIVATE ft_twin_node lcm_transport nlohmann_json::nlohmann_json forgetwin_strict)

add_executable(forge-replay forge_replay_main.cpp)
target_link_libraries(forge-replay PRIVATE ft_replay CLI11::CLI11 forgetwin_strict)
