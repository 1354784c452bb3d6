# The single executable build/bin/eyeloop and its subcommands.
add_executable(eyeloop
  main.cc
  autocalibrate_command.cc
  autocalibration_demo.cc
  autocalibration_report.cc
  option_parser.cc
  ply_file.cc
  bump_option.cc
  calibrate_command.cc
  demo_command.cc
  estimate_json.cc
  estimate_summary.cc
  handeye_file.cc
  intrinsics_option.cc
  lcm_connection.cc
  lcm_recorder.cc
  live_display.cc
  mission_demo.cc
  poses_command.cc
  servo_command.cc
  servo_log.cc
  servo_options.cc
  simrobot_command.cc
  station_demo.cc
  stop_signal.cc
)
target_compile_features(eyeloop PRIVATE cxx_std_17)
target_include_directories(eyeloop PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(eyeloop PRIVATE eyeloop::autocalib eyeloop::calib eyeloop::servo eyeloop::sim eyeloop::vision
  nlohmann_json::nlohmann_json visp_core visp_gui)
install(TARGETS eyeloop EXPORT eyeloopTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
