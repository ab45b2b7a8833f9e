artvs_module(features DEPS artvs_core LIBS OpenMP::OpenMP_CXX)
