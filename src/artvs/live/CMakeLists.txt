artvs_module(live DEPS artvs_servoing)
