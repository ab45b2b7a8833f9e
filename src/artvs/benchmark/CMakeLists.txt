artvs_module(benchmark DEPS artvs_simulation LIBS yaml-cpp)
