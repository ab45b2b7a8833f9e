# ROI mode (METHOD.md section 7): boxes and masks, the ROI tile grid, target detectors (built-in and an external
# process), box trackers and re-detection. Servoing runs inside the box the tracking gives.
artvs_module(roi DEPS artvs_features artvs_matching LIBS ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
