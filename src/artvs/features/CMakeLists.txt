artvs_module(features DEPS artvs_core artvs_engine)
