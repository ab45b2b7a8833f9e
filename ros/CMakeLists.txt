# The ROS 1 layer (Debian 12 packages roscpp 1.15 and friends): three nodes over the library, built with plain CMake
# (no catkin workspace). Skipped with a message where roscpp is not installed.
option(ARTVS_BUILD_ROS "Build the ROS 1 nodes (Debian roscpp)" ON)
if(NOT ARTVS_BUILD_ROS)
  return()
endif()
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ARTVS_ROS QUIET IMPORTED_TARGET roscpp cv_bridge tf2_ros message_filters)
endif()
find_library(ARTVS_ROSBAG_LIB rosbag)
find_library(ARTVS_ROSBAG_STORAGE_LIB rosbag_storage)
find_library(ARTVS_CLASS_LOADER_LIB class_loader)
if(NOT ARTVS_ROS_FOUND OR NOT ARTVS_ROSBAG_LIB OR NOT ARTVS_ROSBAG_STORAGE_LIB)
  message(STATUS "ROS 1 (roscpp, cv_bridge, tf2_ros, rosbag) not found: the ROS nodes are not built "
                 "(scripts/install-deps.sh installs them)")
  return()
endif()
set(ARTVS_HAVE_ROS ON PARENT_SCOPE)
# rosbag's header includes pluginlib, which Debian installs in the ament layout (/usr/include/<package>/<package>).
set(ARTVS_ROS_EXTRA_INCLUDES "")
foreach(pkg pluginlib class_loader rcpputils rcutils ament_index_cpp tinyxml2)
  if(IS_DIRECTORY /usr/include/${pkg}/${pkg})
    list(APPEND ARTVS_ROS_EXTRA_INCLUDES /usr/include/${pkg})
  endif()
endforeach()

add_library(artvs_ros_io STATIC src/ros_io.cpp src/servo_node.cpp)
target_include_directories(artvs_ros_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(artvs_ros_io SYSTEM PUBLIC ${ARTVS_ROS_EXTRA_INCLUDES})
target_compile_options(artvs_ros_io PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
target_link_libraries(artvs_ros_io PUBLIC artvs PkgConfig::ARTVS_ROS ${ARTVS_ROSBAG_LIB} ${ARTVS_ROSBAG_STORAGE_LIB})
if(ARTVS_CLASS_LOADER_LIB)
  target_link_libraries(artvs_ros_io PUBLIC ${ARTVS_CLASS_LOADER_LIB})
endif()

# ROS 1's generated message headers use std::allocator<void>::rebind, removed in C++20: the ROS layer is C++17
# (the library's headers are C++17-clean).
set_target_properties(artvs_ros_io PROPERTIES CXX_STANDARD 17)

foreach(node servo_node sim_camera_node ur_twist_adapter)
  set(src src/${node}.cpp)
  if(node STREQUAL servo_node)
    set(src src/servo_node_main.cpp)
  endif()
  add_executable(artvs_${node} ${src})
  target_compile_options(artvs_${node} PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
  target_link_libraries(artvs_${node} PRIVATE artvs_ros_io)
  set_target_properties(artvs_${node} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin CXX_STANDARD 17)
  install(TARGETS artvs_${node} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
install(DIRECTORY launch DESTINATION ${CMAKE_INSTALL_DATADIR}/artvs/ros)

# build/ros/artvs: a package folder roslaunch finds on ROS_PACKAGE_PATH (package.xml, the node programs, launch/).
set(ARTVS_ROS_PACKAGE_DIR ${PROJECT_BINARY_DIR}/ros/artvs)
file(MAKE_DIRECTORY ${ARTVS_ROS_PACKAGE_DIR})
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/package.xml ${ARTVS_ROS_PACKAGE_DIR}/package.xml SYMBOLIC)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/launch ${ARTVS_ROS_PACKAGE_DIR}/launch SYMBOLIC)
foreach(node servo_node sim_camera_node ur_twist_adapter)
  file(CREATE_LINK ${PROJECT_BINARY_DIR}/bin/artvs_${node} ${ARTVS_ROS_PACKAGE_DIR}/artvs_${node} SYMBOLIC)
endforeach()
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/artvs/ros)

# Benchmark programs (not tests) that start a private rosmaster and the nodes: the node's overhead and the loop's
# latency (results/ros_overhead.txt); the free-running loop at camera rate, synchronous against multi-rate
# (results/camera_rate/ros_multirate.txt).
if(ARTVS_BUILD_BENCH)
  foreach(bench bench_ros_overhead bench_ros_multirate)
    add_executable(${bench} bench/${bench}.cpp ${PROJECT_SOURCE_DIR}/tests/ros/ros_harness.cpp
                            ${PROJECT_SOURCE_DIR}/tests/common/child_process.cpp)
    target_include_directories(${bench} PRIVATE ${PROJECT_SOURCE_DIR}/tests/ros ${PROJECT_SOURCE_DIR}/tests/common)
    target_compile_definitions(${bench} PRIVATE ARTVS_BINARY_DIR="${PROJECT_BINARY_DIR}")
    target_compile_options(${bench} PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
    target_link_libraries(${bench} PRIVATE artvs_ros_io)
    set_target_properties(${bench} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin CXX_STANDARD 17)
    add_dependencies(${bench} artvs_servo_node artvs_sim_camera_node)
  endforeach()
endif()
