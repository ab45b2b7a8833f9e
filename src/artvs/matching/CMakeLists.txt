artvs_module(matching DEPS artvs_features)
