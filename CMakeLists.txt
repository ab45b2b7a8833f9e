cmake_minimum_required(VERSION 3.25)
project(artvs VERSION 0.1.0 LANGUAGES C CXX)  # C: the DDS types idlc generates (ros2/)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(ARTVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ARTVS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ARTVS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(ARTVS_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(ARTVS_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d flann calib3d video tracking videoio)
find_package(dnnl REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(embree 3 REQUIRED)  # ray casting of the 3D scenes (simulation/mesh_renderer.h)
# oneDNN in Debian runs on OpenMP (libgomp); our own loops use the same runtime so that one thread count governs both.
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Warnings for our own targets only (not for third-party headers, which are SYSTEM includes).
set(ARTVS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
    -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports a false -Wuninitialized inside its own AVX-512 intrinsics as inlined by Eigen (GCC bug 105593).
  list(APPEND ARTVS_WARNINGS -Wno-uninitialized)
endif()
set(ARTVS_OPT_FLAGS "")
if(ARTVS_NATIVE)
  list(APPEND ARTVS_OPT_FLAGS -march=native)
endif()
if(ARTVS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The shared folder beside the checkout (paper, fixtures, Hollywood poster); tests skip when it is absent.
set(ARTVS_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Path to the shared/ folder")

function(artvs_module name)
  # A module is one folder under src/artvs, built as one static library; DEPS are the modules it may use.
  cmake_parse_arguments(M "" "" "DEPS;LIBS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  add_library(artvs_${name} STATIC ${srcs})
  target_include_directories(artvs_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(artvs_${name} PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
  target_link_libraries(artvs_${name} PUBLIC ${M_DEPS} ${M_LIBS})
  set_target_properties(artvs_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  install(TARGETS artvs_${name} EXPORT artvsTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# artvs/version.h, generated (installed with the headers).
configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/artvs/version.h @ONLY)

# Dependencies point one way: core <- engine <- backbone; core <- features <- matching <- roi; backbone, roi <- servoing
# <- simulation <- benchmark <- apps; servoing <- live (the robot-side loop) <- ros; live <- benchmark (the match
# overlay in the video of a run). engine is the OpenCV-free ViT numerics; backbone puts images in front of it.
add_subdirectory(src/artvs/core)
add_subdirectory(src/artvs/engine)
add_subdirectory(src/artvs/backbone)
add_subdirectory(src/artvs/features)
add_subdirectory(src/artvs/matching)
add_subdirectory(src/artvs/roi)
add_subdirectory(src/artvs/servoing)
add_subdirectory(src/artvs/live)
add_subdirectory(src/artvs/simulation)
add_subdirectory(src/artvs/benchmark)
add_subdirectory(src/artvs/node)

# The one library users link: everything above.
add_library(artvs INTERFACE)
target_link_libraries(artvs INTERFACE artvs_benchmark artvs_live artvs_node)
# The public structs hold Eigen fixed-size members (Pose in Frame, for one), whose alignment follows the instruction
# set: a user's project must compile with the library's -march, or the two disagree on the structs' layout. Our own
# targets already use ARTVS_OPT_FLAGS; the installed package passes the flag on (ARTVS_NATIVE=OFF: no flag either side).
if(ARTVS_NATIVE)
  target_compile_options(artvs INTERFACE $<INSTALL_INTERFACE:-march=native>)
endif()
add_library(artvs::artvs ALIAS artvs)

# `cmake --install`: headers (umbrella <artvs/artvs.h>), the module libraries, the CLI and artvsConfig.cmake with
# the exported target artvs::artvs; a user's project then needs only find_package(artvs).
include(cmake/artvsInstall.cmake)

add_subdirectory(apps/artvs)
add_subdirectory(python)  # the Python module artvs (python/CMakeLists.txt; ARTVS_BUILD_PYTHON)
add_subdirectory(ros)     # the ROS 1 nodes (ros/CMakeLists.txt; ARTVS_BUILD_ROS, on where roscpp is installed)
add_subdirectory(ros2)    # the ROS 2 nodes on DDS (ros2/CMakeLists.txt; ARTVS_BUILD_ROS2, on where cyclonedds-dev is installed)

if(ARTVS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ARTVS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(ARTVS_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
