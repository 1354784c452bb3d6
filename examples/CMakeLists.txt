# Examples for people connecting eyeloop to other robots (docs/protocol.md); built with the
# project, so CI keeps them compiling.
add_executable(example_stub_robot_bridge stub_robot_bridge.cc)
target_compile_features(example_stub_robot_bridge PRIVATE cxx_std_17)
target_link_libraries(example_stub_robot_bridge PRIVATE eyeloop::messages eyeloop::sim)
