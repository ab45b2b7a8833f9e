# libFuzzer targets (configure with clang and -DARTVS_BUILD_FUZZ=ON; scripts/run-fuzz.sh does both).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ARTVS_BUILD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# The checkpoint parsers only (safetensors header + config.json): no oneDNN, no OpenMP in the fuzzed binary.
add_executable(fuzz_checkpoint fuzz_checkpoint.cpp ${PROJECT_SOURCE_DIR}/src/artvs/engine/safetensors.cpp
                               ${PROJECT_SOURCE_DIR}/src/artvs/engine/vit_config.cpp)
target_include_directories(fuzz_checkpoint PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(fuzz_checkpoint PRIVATE ${ARTVS_WARNINGS} -g -O1 -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_checkpoint PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_checkpoint PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(fuzz_checkpoint PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The ROS 2 inputs (issue 41 item 7): CDR samples of every type the DDS nodes read, and the rosbag2 readers (MCAP
# from memory, sqlite3 through a temporary file). Our sources compiled here with the fuzzer's instrumentation;
# Cyclone, SQLite and the idlc-generated type tables are the system's / the build's (not instrumented).
function(artvs_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS;DEFS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/ros2/src
                                             ${PROJECT_BINARY_DIR}/include)
  target_compile_definitions(${name} PRIVATE ${F_DEFS})
  target_compile_options(${name} PRIVATE ${ARTVS_WARNINGS} -g -O1 -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

if(TARGET artvs_ros2_msgs)
  find_package(SQLite3 REQUIRED)  # its imported target is ros2/'s only
  artvs_fuzz_target(fuzz_ros2_cdr SOURCES fuzz_ros2_cdr.cpp ${PROJECT_SOURCE_DIR}/ros2/src/cdr.cpp
                    ${PROJECT_SOURCE_DIR}/ros2/src/ros2_convert.cpp ${PROJECT_SOURCE_DIR}/src/artvs/node/node_messages.cpp
                    ${PROJECT_SOURCE_DIR}/src/artvs/live/depth_image.cpp
                    LIBS artvs_ros2_msgs Eigen3::Eigen opencv_core opencv_imgproc)
  artvs_fuzz_target(fuzz_mcap SOURCES fuzz_mcap.cpp ${PROJECT_SOURCE_DIR}/ros2/src/rosbag2_reader.cpp
                    DEFS ${ARTVS_ROSBAG2_DEFS} LIBS ${ARTVS_ROSBAG2_LIBS})
  artvs_fuzz_target(fuzz_db3 SOURCES fuzz_db3.cpp ${PROJECT_SOURCE_DIR}/ros2/src/rosbag2_reader.cpp
                    DEFS ${ARTVS_ROSBAG2_DEFS} LIBS ${ARTVS_ROSBAG2_LIBS})
else()
  message(STATUS "fuzz: Cyclone DDS not found, the ROS 2 fuzz targets are not built")
endif()

# The external detector protocol's answer lines (src/artvs/roi/external_detector.cpp).
artvs_fuzz_target(fuzz_detector_answer SOURCES fuzz_detector_answer.cpp
                  ${PROJECT_SOURCE_DIR}/src/artvs/roi/external_detector.cpp ${PROJECT_SOURCE_DIR}/src/artvs/roi/roi_box.cpp
                  LIBS nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
