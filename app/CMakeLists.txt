# eyeloop::app: the commands (option parsing, reports, the demos), a library so that tests call
# them directly. Two executables (app/dispatch.h): build/bin/eyeloop (main.cc) runs `calibrate`
# on station files itself and execs libexec/eyeloop/eyeloop-full (main_full.cc) for the rest;
# linked with --as-needed, the former loads no ViSP vision module nor OpenCV codec
# (docs/benchmarks/startup.md).
add_library(eyeloop_app STATIC
  autocalibrate_command.cc
  autocalibration_demo.cc
  autocalibration_report.cc
  option_parser.cc
  ply_file.cc
  bump_option.cc
  calibrate_backends.cc
  calibrate_command.cc
  calibrate_log.cc
  calibrate_streams.cc
  calibrate_time_offset.cc
  camera_command.cc
  image_order.cc
  demo_command.cc
  dispatch.cc
  drop_log.cc
  estimate_json.cc
  estimate_advice.cc
  estimate_summary.cc
  export_option.cc
  handeye_file.cc
  intrinsics_option.cc
  lcm_connection.cc
  live_display.cc
  mission_demo.cc
  option_groups.cc
  poses_command.cc
  progress_line.cc
  servo_command.cc
  servo_log.cc
  servo_options.cc
  servo_report.cc
  simrobot_command.cc
  simulator_defaults.cc
  station_demo.cc
  station_detections.cc
  station_residuals_report.cc
  stop_signal.cc
  target_option.cc
)
add_library(eyeloop::app ALIAS eyeloop_app)
target_compile_features(eyeloop_app PUBLIC cxx_std_17)
target_include_directories(eyeloop_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eyeloop_app PUBLIC eyeloop::autocalib eyeloop::calib eyeloop::camera eyeloop::core eyeloop::io
  eyeloop::messages eyeloop::peers eyeloop::recording eyeloop::robot eyeloop::servo eyeloop::sim eyeloop::vision
  nlohmann_json::nlohmann_json PRIVATE visp_core visp_gui)

add_executable(eyeloop_full main_full.cc)
target_link_libraries(eyeloop_full PRIVATE eyeloop::app)
set_target_properties(eyeloop_full PROPERTIES OUTPUT_NAME eyeloop-full
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/libexec/eyeloop)
install(TARGETS eyeloop_full RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/eyeloop)

add_executable(eyeloop main.cc)
target_link_libraries(eyeloop PRIVATE eyeloop::app)
target_link_options(eyeloop PRIVATE -Wl,--as-needed)
add_dependencies(eyeloop eyeloop_full)
install(TARGETS eyeloop EXPORT eyeloopTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
