# oneDNN in Debian runs on OpenMP (libgomp); our own loops use the same runtime so that one thread count governs both.
find_package(OpenMP REQUIRED COMPONENTS CXX)
artvs_module(engine DEPS artvs_core LIBS DNNL::dnnl OpenMP::OpenMP_CXX)
