artvs_module(engine DEPS artvs_core LIBS DNNL::dnnl OpenMP::OpenMP_CXX)
