#pragma once
// A ROS 2 program's command line without rcl: `--ros-args` with `--params-file FILE`, `-p name:=value`,
// `-r from:=to`, `-r __node:=name` and `-r __ns:=/ns`, as `ros2 run` passes them; ROS 1's `_name:=value` works too.
#include <map>
#include <string>

#include "artvs/node/node_params.h"

namespace artvs::ros2 {

struct RosArgs {
  std::string node_name, ns = "/";
  std::map<std::string, std::string> remaps;
  node::ParamLookup params;
};

// Error when an argument is malformed or the parameters file cannot be read.
RosArgs parseRosArgs(int argc, char** argv, const std::string& default_node_name);

}  // namespace artvs::ros2
