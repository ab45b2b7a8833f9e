# A user's project against the installed artvs package (tests/install/test_install.sh builds it).
cmake_minimum_required(VERSION 3.25)
project(artvs_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(artvs 0.1 REQUIRED)
add_executable(servo_step main.cpp)
target_link_libraries(servo_step PRIVATE artvs::artvs)
