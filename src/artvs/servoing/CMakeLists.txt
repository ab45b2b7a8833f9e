artvs_module(servoing DEPS artvs_backbone artvs_matching artvs_roi)
