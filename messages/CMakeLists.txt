# eyeloop::messages: the LCM types of eyeloop's nodes, generated to C++ headers with lcm-gen
# (LCM 1.3.1 ships no CMake support), the channel names and rates (channels.h), and the
# conversions between messages and eyeloop's types (image_message.h), the validated decoding of
# received bytes (validated_decode.h), the one-sender-at-a-time rule (session_lock.h) and the EINTR-safe wait of the nodes' loops (lcm_wait.h).
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)

set(EYELOOP_LCM_TYPES
  camera_image_t
  camera_info_t
  handeye_estimate_t
  robot_state_t
  servo_status_t
  tag_detections_t
  velocity_command_t
)
set(generated_dir ${CMAKE_CURRENT_BINARY_DIR}/include)
set(generated_headers)
foreach(type ${EYELOOP_LCM_TYPES})
  set(header ${generated_dir}/eyeloop_msgs/${type}.hpp)
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${generated_dir}
            ${CMAKE_CURRENT_SOURCE_DIR}/${type}.lcm
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${type}.lcm
    COMMENT "lcm-gen ${type}.lcm"
    VERBATIM)
  list(APPEND generated_headers ${header})
endforeach()
add_custom_target(eyeloop_messages_generated DEPENDS ${generated_headers})

add_library(eyeloop_messages
  camera_info_message.cc
  image_message.cc
  lcm_wait.cc
  session_lock.cc
  validated_decode.cc
  ${generated_headers}
)
add_library(eyeloop::messages ALIAS eyeloop_messages)
set_target_properties(eyeloop_messages PROPERTIES EXPORT_NAME messages)
add_dependencies(eyeloop_messages eyeloop_messages_generated)
target_compile_features(eyeloop_messages PUBLIC cxx_std_17)
target_include_directories(eyeloop_messages PUBLIC
  $<BUILD_INTERFACE:${generated_dir}> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/eyeloop>)
target_link_libraries(eyeloop_messages PUBLIC eyeloop::core eyeloop::vision PkgConfig::LCM)
install(TARGETS eyeloop_messages EXPORT eyeloopTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES camera_info_message.h channels.h image_message.h lcm_wait.h session_lock.h validated_decode.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/messages)
install(FILES ${generated_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eyeloop/eyeloop_msgs)
# The message definitions themselves, for a bridge in another language (lcm-gen; docs/protocol.md).
list(TRANSFORM EYELOOP_LCM_TYPES APPEND .lcm OUTPUT_VARIABLE lcm_files)
install(FILES ${lcm_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/eyeloop/lcm)

# The Java types, packed as a jar, so that lcm-spy decodes every field: built when a JDK and
# LCM's own jar (Debian's liblcm-java, which scripts/install-packages installs) are found.
# docs/protocol.md gives the command that runs lcm-spy with it.
find_package(Java 1.8 COMPONENTS Development QUIET)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(Java_FOUND AND LCM_JAR)
  include(UseJava)
  set(java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
  list(TRANSFORM EYELOOP_LCM_TYPES PREPEND ${java_dir}/eyeloop_msgs/ OUTPUT_VARIABLE java_sources)
  list(TRANSFORM java_sources APPEND .java)
  list(TRANSFORM lcm_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE lcm_paths)
  add_custom_command(
    OUTPUT ${java_sources}
    COMMAND ${LCM_GEN} --java --jpath ${java_dir} ${lcm_paths}
    DEPENDS ${lcm_paths}
    COMMENT "lcm-gen --java"
    VERBATIM)
  add_jar(eyeloop_lcm_java SOURCES ${java_sources} INCLUDE_JARS ${LCM_JAR}
    OUTPUT_NAME eyeloop-lcm-types OUTPUT_DIR ${PROJECT_BINARY_DIR}/share/java)
  install_jar(eyeloop_lcm_java DESTINATION ${CMAKE_INSTALL_DATADIR}/eyeloop/java)
  set(EYELOOP_LCM_JAVA_MESSAGE "the Java types for lcm-spy: ${PROJECT_BINARY_DIR}/share/java/eyeloop-lcm-types.jar")
else()
  set(EYELOOP_LCM_JAVA_MESSAGE "no Java types for lcm-spy (needs javac and ${LCM_JAR})")
endif()
message(STATUS "eyeloop: ${EYELOOP_LCM_JAVA_MESSAGE}")
