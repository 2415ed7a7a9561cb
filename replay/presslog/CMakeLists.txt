# replay/presslog: press logs. CSV reader, PressSample <-> lcmt_press_measurement, LCM log files
# in press time, and the forge-log-convert program.

# The sample struct and its conversion to/from the message, header-only: the twin can use it
# without the CSV reader or the LCM transport.
add_library(ft_press_sample INTERFACE)
target_include_directories(ft_press_sample INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_press_sample INTERFACE ft_msgs)

add_library(ft_presslog STATIC csv_reader.cpp lcm_log.cpp)
target_include_directories(ft_presslog PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_presslog
  PUBLIC ft_press_sample ft_msgs
  PRIVATE forgetwin_strict lcm_transport)

add_executable(forge-log-convert forge_log_convert.cpp)
target_link_libraries(forge-log-convert PRIVATE ft_presslog forgetwin_strict CLI11::CLI11)
