include(GoogleTest)
find_package(VISP QUIET)
# VISPConfig.cmake sets CMAKE_CXX_STANDARD to 17 in this scope; the tests are C++20 like the rest of the project.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# One GoogleTest program per module folder: tests/<module>/test_*.cpp.
function(artvs_test_module name)
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${name}/test_*.cpp")
  if(NOT srcs)
    return()
  endif()
  add_executable(test_${name} ${srcs})
  target_include_directories(test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(test_${name} PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
  target_compile_definitions(test_${name} PRIVATE ARTVS_SHARED_DIR="${ARTVS_SHARED_DIR}"
                                                  ARTVS_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                                  ARTVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_${name} PRIVATE artvs GTest::gtest GTest::gtest_main ${ARGN})
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

artvs_test_module(core)
artvs_test_module(engine)
artvs_test_module(backbone)
artvs_test_module(features)
artvs_test_module(matching)
artvs_test_module(roi)
if(VISP_FOUND)
  artvs_test_module(servoing ${VISP_LIBRARIES})
  artvs_test_module(simulation ${VISP_LIBRARIES})
  artvs_test_module(live ${VISP_LIBRARIES})
  foreach(t test_servoing test_simulation test_live)
    if(TARGET ${t})
      target_include_directories(${t} SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
      target_compile_definitions(${t} PRIVATE ARTVS_HAVE_VISP=1)
      # ViSP 3.5's headers (vpArray2D) are not valid C++20: the programs that include them build as C++17.
      set_target_properties(${t} PROPERTIES CXX_STANDARD 17)
    endif()
  endforeach()
else()
  message(WARNING "ViSP not found: the ViSP reference tests are built without it and skip")
  artvs_test_module(servoing)
  artvs_test_module(simulation)
  artvs_test_module(live)
endif()
artvs_test_module(benchmark)
# The middleware-free node layer (src/artvs/node): every tests/node/test_*.cpp is part of test_node.
artvs_test_module(node)

# The ROS 1 nodes against a private rosmaster per test (ros/CMakeLists.txt builds them where roscpp is installed).
if(TARGET artvs_ros_io)
  add_executable(test_ros ros/test_ros_nodes.cpp ros/ros_harness.cpp common/child_process.cpp)
  target_compile_options(test_ros PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
  target_compile_definitions(test_ros PRIVATE ARTVS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_include_directories(test_ros PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ros ${CMAKE_CURRENT_SOURCE_DIR}/common)
  target_link_libraries(test_ros PRIVATE artvs_ros_io GTest::gtest GTest::gtest_main)
  set_target_properties(test_ros PROPERTIES CXX_STANDARD 17)  # ROS 1 message headers (ros/CMakeLists.txt)
  add_dependencies(test_ros artvs_servo_node artvs_sim_camera_node artvs_ur_twist_adapter)
  gtest_discover_tests(test_ros DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 SKIP_REGULAR_EXPRESSION "SKIPPED: ")
endif()

# The CLI tests run the artvs program itself (test_roi: `artvs detect --serve` as the external detector process).
foreach(t test_benchmark test_roi)
  if(TARGET ${t})
    add_dependencies(${t} artvs_cli)
  endif()
endforeach()

# `artvs report --html` in Debian's headless Chromium, started and stopped by PID (common/child_process); skipped,
# visibly, where chromium is missing, unless CI=true.
add_executable(test_browser browser/test_report_browser.cpp common/child_process.cpp)
target_compile_options(test_browser PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
target_compile_definitions(test_browser PRIVATE ARTVS_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(test_browser PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(test_browser PRIVATE nlohmann_json::nlohmann_json ${OpenCV_LIBS} GTest::gtest GTest::gtest_main)
add_dependencies(test_browser artvs_cli)
gtest_discover_tests(test_browser DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIPPED: ")

# The figure and summary scripts (scripts/plot-results.py, summarise-results.sh) under Debian's Python, which
# has python3-matplotlib; a pyenv or virtualenv python3 on PATH would not.
find_program(ARTVS_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(ARTVS_DEBIAN_PYTHON)
  add_test(NAME PlotResults.FiguresShowTheReportRowsAndRejectBadInput
           COMMAND ${ARTVS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_results.py
                   $<TARGET_FILE:artvs_cli> ${PROJECT_SOURCE_DIR}/scripts/plot-results.py)
  set_tests_properties(PlotResults.FiguresShowTheReportRowsAndRejectBadInput PROPERTIES TIMEOUT 300
                       SKIP_REGULAR_EXPRESSION "SKIPPED: ")
  add_test(NAME SummariseResults.SummaryFollowsTheResultFilesAndSurvivesABadOne
           COMMAND ${ARTVS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_summarise_results.py
                   $<TARGET_FILE:artvs_cli> ${PROJECT_SOURCE_DIR}/scripts/summarise-results.sh)
  set_tests_properties(SummariseResults.SummaryFollowsTheResultFilesAndSurvivesABadOne PROPERTIES TIMEOUT 300
                       SKIP_REGULAR_EXPRESSION "SKIPPED: ")
  add_test(NAME CameraRatePaired.PairsTimeToGoalOverTheTrialsBothConverged
           COMMAND ${ARTVS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_camera_rate_paired.py
                   ${PROJECT_SOURCE_DIR}/scripts/camera-rate-paired.py)
  set_tests_properties(CameraRatePaired.PairsTimeToGoalOverTheTrialsBothConverged PROPERTIES TIMEOUT 120)
  # Campaigns (scripts/campaign.py): on this machine and bad input always; as a Slurm job array on a private
  # single-node Slurm that the test starts and stops, skipped (visibly) where Slurm cannot start unless CI=true.
  set(ARTVS_CAMPAIGN_TEST ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_campaign.py $<TARGET_FILE:artvs_cli>
                          ${PROJECT_SOURCE_DIR}/scripts/campaign.py)
  add_test(NAME Campaign.LocalRunMatchesAPlainRunAndBadInputIsRefused
           COMMAND ${ARTVS_DEBIAN_PYTHON} ${ARTVS_CAMPAIGN_TEST} CampaignBadInput CampaignLocal)
  set_tests_properties(Campaign.LocalRunMatchesAPlainRunAndBadInputIsRefused PROPERTIES TIMEOUT 600)
  add_test(NAME Campaign.SlurmArrayMatchesAPlainRunAndResumesACancelledTask
           COMMAND ${ARTVS_DEBIAN_PYTHON} ${ARTVS_CAMPAIGN_TEST} CampaignSlurm)
  set_tests_properties(Campaign.SlurmArrayMatchesAPlainRunAndResumesACancelledTask PROPERTIES TIMEOUT 600
                       SKIP_REGULAR_EXPRESSION "SKIPPED: ")
endif()

# The README's "Ways in" commands, as typed, against this build.
add_test(NAME Docs.ReadmeCommandsRunAsTyped
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_readme_commands.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Docs.ReadmeCommandsRunAsTyped PROPERTIES TIMEOUT 600)

# The installed package: cmake --install into a fresh prefix, a user's project built against it (docs/library.md snippet).
add_test(NAME Install.ConsumerProjectBuildsAgainstTheInstalledPackage
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Install.ConsumerProjectBuildsAgainstTheInstalledPackage PROPERTIES TIMEOUT 600)

# ROS 2 over DDS: bytes against the ROS 2 fixtures and the npm encoder, the DDS nodes as processes on loopback.
if(TARGET artvs_ros2_io)
  add_executable(test_ros2 ros2/test_ros2.cpp ros2/test_ros2_moveit.cpp ros2/test_ros2_fastdds.cpp ros2/test_ros2_security.cpp
                           ros2/test_ros2_bag.cpp common/child_process.cpp)
  target_compile_options(test_ros2 PRIVATE ${ARTVS_WARNINGS} ${ARTVS_OPT_FLAGS})
  target_compile_definitions(test_ros2 PRIVATE ARTVS_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                               ARTVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               ARTVS_SHARED_DIR="${ARTVS_SHARED_DIR}")
  target_include_directories(test_ros2 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ros2 ${CMAKE_CURRENT_SOURCE_DIR}/common)
  target_link_libraries(test_ros2 PRIVATE artvs_ros2_io GTest::gtest GTest::gtest_main)
  add_dependencies(test_ros2 artvs_ros2_servo_node artvs_ros2_sim_camera_node artvs_ros2_moveit_servo_output)
  add_subdirectory(ros2/junk_peer)
  add_dependencies(test_ros2 artvs_dds_junk_peer)
  add_subdirectory(ros2/fastdds_peer)
  if(TARGET artvs_fastdds_peer)
    add_dependencies(test_ros2 artvs_fastdds_peer)
    target_compile_definitions(test_ros2 PRIVATE ARTVS_HAVE_FASTDDS_PEER=1)
  endif()
  gtest_discover_tests(test_ros2 DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIPPED: ")
endif()
