artvs_module(core LIBS Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
target_include_directories(artvs_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
