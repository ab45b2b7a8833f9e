# ROS 2 over plain DDS (design/ROS2.md): the nodes on Debian's Cyclone DDS C API, types from our IDL compiled by
# idlc, no rclcpp. Skipped with a message where cyclonedds-dev is not installed (scripts/install-deps.sh installs it).
option(ARTVS_BUILD_ROS2 "Build the ROS 2 (DDS) nodes (Debian cyclonedds-dev)" ON)
if(NOT ARTVS_BUILD_ROS2)
  return()
endif()
find_package(CycloneDDS QUIET)
if(NOT CycloneDDS_FOUND)
  message(STATUS "Cyclone DDS not found: the ROS 2 nodes are not built (scripts/install-deps.sh installs it)")
  return()
endif()
set(ARTVS_HAVE_ROS2 ON PARENT_SCOPE)

# final: ROS 2 types have no extensibility annotations; no type information, as rmw_cyclonedds_cpp sends none.
idlc_generate(TARGET artvs_ros2_types FILES idl/ros2_messages.idl idl/ros2_services.idl
              DEFAULT_EXTENSIBILITY final NO_TYPE_INFO)

# The generated C compiled once, into a library of its own (idlc's target hands its sources to every consumer).
add_library(artvs_ros2_msgs STATIC)
target_link_libraries(artvs_ros2_msgs PRIVATE artvs_ros2_types PUBLIC CycloneDDS::ddsc)
target_include_directories(artvs_ros2_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

add_library(artvs_ros2_io STATIC src/cdr.cpp src/dds.cpp src/ros2_args.cpp src/ros2_convert.cpp)
target_include_directories(artvs_ros2_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(artvs_ros2_io PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
# Debian installs Cyclone's DDS Security plugins beside the library, in a folder of their own.
find_path(ARTVS_DDS_SECURITY_DIR libdds_security_auth.so
          PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} NO_DEFAULT_PATH)
if(NOT ARTVS_DDS_SECURITY_DIR)
  set(ARTVS_DDS_SECURITY_DIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE})
  message(STATUS "Cyclone's security plugins not found: SROS2 keystores will be refused at start")
endif()
target_compile_definitions(artvs_ros2_io PRIVATE ARTVS_DDS_SECURITY_DIR="${ARTVS_DDS_SECURITY_DIR}")
target_link_libraries(artvs_ros2_io PUBLIC artvs artvs_ros2_msgs artvs_rosbag2)

# rosbag2 recordings (`--bag`): sqlite3 (.db3) through Debian's libsqlite3-dev, MCAP by our parser, its lz4 and zstd
# chunks where liblz4-dev / libzstd-dev are installed (scripts/install-deps.sh installs both). No DDS in it: the fuzz
# build compiles the same source (fuzz/CMakeLists.txt, ARTVS_ROSBAG2_* below).
find_package(SQLite3 REQUIRED)
find_path(ARTVS_LZ4_INCLUDE lz4frame.h)
find_library(ARTVS_LZ4_LIBRARY lz4)
find_path(ARTVS_ZSTD_INCLUDE zstd.h)
find_library(ARTVS_ZSTD_LIBRARY zstd)
set(rosbag2_defs "")
set(rosbag2_libs SQLite::SQLite3 yaml-cpp)
if(ARTVS_LZ4_INCLUDE AND ARTVS_LZ4_LIBRARY)
  list(APPEND rosbag2_defs ARTVS_MCAP_LZ4)
  list(APPEND rosbag2_libs ${ARTVS_LZ4_LIBRARY})
else()
  message(STATUS "liblz4-dev not found: MCAP lz4 chunks are refused")
endif()
if(ARTVS_ZSTD_INCLUDE AND ARTVS_ZSTD_LIBRARY)
  list(APPEND rosbag2_defs ARTVS_MCAP_ZSTD)
  list(APPEND rosbag2_libs ${ARTVS_ZSTD_LIBRARY})
else()
  message(STATUS "libzstd-dev not found: MCAP zstd chunks are refused")
endif()
set(ARTVS_ROSBAG2_DEFS ${rosbag2_defs} PARENT_SCOPE)
set(ARTVS_ROSBAG2_LIBS ${rosbag2_libs} PARENT_SCOPE)
add_library(artvs_rosbag2 STATIC src/rosbag2_reader.cpp)
target_include_directories(artvs_rosbag2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(artvs_rosbag2 PRIVATE ${rosbag2_defs})
target_compile_options(artvs_rosbag2 PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
target_link_libraries(artvs_rosbag2 PRIVATE ${rosbag2_libs})

foreach(program servo_node sim_camera_node moveit_servo_output)
  add_executable(artvs_ros2_${program} src/${program}_main.cpp)
  target_compile_options(artvs_ros2_${program} PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
  target_link_libraries(artvs_ros2_${program} PRIVATE artvs_ros2_io)
  set_target_properties(artvs_ros2_${program} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS artvs_ros2_${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

# The DDS node's overhead, its latency and a soak (a benchmark program, not a test; results/ros2_overhead.txt).
if(ARTVS_BUILD_BENCH)
  add_executable(bench_ros2_overhead bench/bench_ros2_overhead.cpp ${PROJECT_SOURCE_DIR}/tests/common/child_process.cpp)
  target_include_directories(bench_ros2_overhead PRIVATE ${PROJECT_SOURCE_DIR}/tests/ros2 ${PROJECT_SOURCE_DIR}/tests/common)
  target_compile_definitions(bench_ros2_overhead PRIVATE ARTVS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_compile_options(bench_ros2_overhead PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
  target_link_libraries(bench_ros2_overhead PRIVATE artvs_ros2_io)
  set_target_properties(bench_ros2_overhead PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  add_dependencies(bench_ros2_overhead artvs_ros2_servo_node artvs_ros2_sim_camera_node)
endif()
