#!/usr/bin/env bash
# Builds the interface packages the rclpy peer decodes the node's messages with, using rosidl
# from the ROS 2 Jazzy wheels in VENV (scripts/requirements-ros.txt), into OUT/install:
#
# - ros/lqri_msgs, the project's own (as colcon builds it on a robot);
# - nav2_msgs with SpeedLimit alone, written out here (Nav2's message, three fields; the
#   wheels do not carry nav2_msgs).
#
#     scripts/build_ros_interfaces.sh VENV OUT
#
# The wheels' CMake targets name an include folder of the machine that built them; CMake
# reports it as an error while configuring, and the build still completes and works, so a
# configuring step's status is not taken as the build's: the packages' Python modules are.
set -uo pipefail
venv=$(cd "$1" && pwd)
mkdir -p "$2"
out=$(cd "$2" && pwd)
here=$(cd "$(dirname "$0")/.." && pwd)
export AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv" PATH="$venv/bin:$PATH"

nav2="$out/src/nav2_msgs"
mkdir -p "$nav2/msg"
cat > "$nav2/msg/SpeedLimit.msg" <<'MSG'
# nav2_msgs/msg/SpeedLimit, as Nav2 defines it.
std_msgs/Header header
bool percentage
float64 speed_limit
MSG
cat > "$nav2/package.xml" <<'XML'
<?xml version="1.0"?>
<package format="3">
  <name>nav2_msgs</name>
  <version>0.0.0</version>
  <description>Nav2's SpeedLimit alone, for the lqri peer's tests.</description>
  <maintainer email="lqri@example.org">lqri developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>std_msgs</depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
XML
cat > "$nav2/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.8)
project(nav2_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME} "msg/SpeedLimit.msg" DEPENDENCIES std_msgs)
ament_package()
CMAKE

for pkg in "$here/ros/lqri_msgs" "$nav2"; do
  name=$(basename "$pkg")
  build="$out/build/$name"
  log="$out/build-$name.log"
  cmake -S "$pkg" -B "$build" -DCMAKE_INSTALL_PREFIX="$out/install" \
    -DPython3_EXECUTABLE="$venv/bin/python" -DBUILD_TESTING=OFF > "$log" 2>&1
  if ! { cmake --build "$build" -j2 && cmake --install "$build"; } >> "$log" 2>&1; then
    echo "building $name failed; the end of $log:" >&2
    tail -20 "$log" >&2
    exit 1
  fi
done
site="$out/install/lib/python3.11/site-packages"
for module in lqri_msgs nav2_msgs; do
  if [ ! -d "$site/$module" ]; then
    echo "$module was not built (see $out/build-$module.log)" >&2
    exit 1
  fi
done
echo "built lqri_msgs and nav2_msgs into $out/install"
