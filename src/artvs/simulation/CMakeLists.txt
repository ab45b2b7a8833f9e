artvs_module(simulation DEPS artvs_servoing LIBS embree)
