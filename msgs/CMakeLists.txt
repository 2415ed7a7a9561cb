# msgs/: LCM types, generated at build time. The type library `ft_msgs` carries only the
# generated headers and LCM's header-only coretypes, not the transport (link lcm_transport for
# that).
lcm_generate_cpp(TARGET ft_msgs FILES
  lcmt_press_measurement.lcm
  lcmt_twin_prediction.lcm
  lcmt_twin_field.lcm
  lcmt_twin_status.lcm
  lcmt_twin_timing.lcm
  lcmt_twin_estimate.lcm
  lcmt_twin_command.lcm)
