#pragma once
// The public API of the artvs library in one header (find_package(artvs), target artvs::artvs):
//   backbones     openBackbone("builtin" | checkpoint folder), Backbone::extract          backbone/backbone.h
//   methods       MethodConfig (the preset keys), makeMethod / MethodFactory, ServoMethod  servoing/method_factory.h
//   control law   IbvsController, PointFeatures                                            servoing/ibvs.h
//   ROI mode      boxes and masks, trackers, RoiTracking, built-in and external detectors  roi/
//   simulator     PosterScene, Renderer, cluttered scenes, the 500 initial poses, runTrial simulation/
//   benchmark     SimRunConfig from preset keys, runSimulation, the report                 benchmark/
//   live robot    LiveServo (alignment roll, stop rules, faults, grasp), CommandFilter     live/
// Images and depth are cv::Mat (8-bit BGR, float32 metres), geometry is Eigen (Pose, Twist: core/types.h).
#include "artvs/version.h"

#include "artvs/core/correspondence.h"
#include "artvs/core/error.h"
#include "artvs/core/feature_grid.h"
#include "artvs/core/image_resize.h"
#include "artvs/core/types.h"

#include "artvs/backbone/backbone.h"

#include "artvs/roi/box_tracker.h"
#include "artvs/roi/external_detector.h"
#include "artvs/roi/feature_detector.h"
#include "artvs/roi/roi_box.h"
#include "artvs/roi/roi_tracking.h"
#include "artvs/roi/target_detector.h"

#include "artvs/servoing/ibvs.h"
#include "artvs/servoing/method_factory.h"
#include "artvs/servoing/point_features.h"
#include "artvs/servoing/servo_method.h"

#include "artvs/live/depth_image.h"
#include "artvs/live/grasp.h"
#include "artvs/live/live_servo.h"
#include "artvs/live/twist_frame.h"
#include "artvs/live/twist_safety.h"

#include "artvs/simulation/cluttered_scene.h"
#include "artvs/simulation/perturbation.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"
#include "artvs/simulation/trial.h"

#include "artvs/benchmark/report.h"
#include "artvs/benchmark/sim_runner.h"
#include "artvs/benchmark/sim_settings.h"
#include "artvs/benchmark/tracking_benchmark.h"
