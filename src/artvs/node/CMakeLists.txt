# The robot node without its middleware: parameters, messages, frame synchronisation, the servo node's threads and
# faults, the simulated camera-robot. ros/ (ROS 1) and ros2/ (DDS) are thin transports over it.
artvs_module(node DEPS artvs_live artvs_benchmark artvs_roi)
