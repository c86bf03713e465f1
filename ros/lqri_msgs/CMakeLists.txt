# lqri_msgs: the interface package of `lqri node`'s status message, for a ROS 2 workspace
# (`colcon build --packages-select lqri_msgs`), so that `ros2 topic echo NS/lqri/status` can
# decode it. The node itself needs nothing of it: it writes the same layout in Rust.
cmake_minimum_required(VERSION 3.8)
project(lqri_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Status.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
