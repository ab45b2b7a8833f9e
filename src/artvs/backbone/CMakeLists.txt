artvs_module(backbone DEPS artvs_engine)
