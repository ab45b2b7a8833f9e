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
