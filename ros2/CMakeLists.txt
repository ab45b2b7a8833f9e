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
target_link_libraries(artvs_ros2_io PUBLIC artvs artvs_ros2_msgs)

foreach(program servo_node sim_camera_node moveit_servo_output)
  add_executable(artvs_ros2_${program} src/${program}_main.cpp)
  target_compile_options(artvs_ros2_${program} PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
  target_link_libraries(artvs_ros2_${program} PRIVATE artvs_ros2_io)
  set_target_properties(artvs_ros2_${program} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS artvs_ros2_${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
