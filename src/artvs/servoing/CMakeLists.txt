artvs_module(servoing DEPS artvs_matching)
