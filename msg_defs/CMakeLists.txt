cmake_minimum_required(VERSION 3.20)
project(roadheader_twin_msgs)

# Plain ROS 2 interface package: `colcon build` in a ROS 2 workspace builds it as is.
# tools/build_interfaces.sh builds the same file into the project's venv (ROS 2 from PyPI wheels)
# and injects tools/rosidl_wheel_include_fix.cmake with -DCMAKE_PROJECT_INCLUDE; nothing here
# knows about that.

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ChannelInfo.msg"
  "msg/AccelerationBlock.msg"
  "msg/CuttingLoad.msg"
  "msg/RotorState.msg"
  "msg/ConditionIndicators.msg"
  "msg/Spectrum.msg"
  "msg/OperatingPoint.msg"
  "msg/MachineState.msg"
  "msg/LoadEstimate.msg"
  "msg/BearingLoadEstimate.msg"
  "msg/RockEstimate.msg"
  "msg/BearingLife.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
