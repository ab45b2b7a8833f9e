artvs_module(benchmark DEPS artvs_simulation artvs_live LIBS yaml-cpp)
