<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gearbox_sim_ros</name>
  <version>0.1.0</version>
  <description>Gearbox vibration simulator for ROS 2: simulates a spur gear pair with tooth faults and publishes chunked accelerometer signals, fault state and diagnostics.</description>
  <maintainer email="gearbox-sim@example.com">gearbox_sim_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- test/test_package_manifest.py checks this list against the imports of the
       installed code and the launch file: every import declared, nothing extra. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>gearbox_sim_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-h5py</exec_depend>
  <!-- the installed pytest plugin (the gearbox_sim fixture for users' tests) -->
  <exec_depend>python3-pytest</exec_depend>
  <!-- no rosdep key in rosdistro: rosdep/gearbox_sim_ros.yaml maps them to pip (README) -->
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-dask-pip</exec_depend>
  <exec_depend>python3-distributed-pip</exec_depend>
  <exec_depend>python3-xarray-pip</exec_depend>
  <exec_depend>python3-pyarrow-pip</exec_depend>
  <exec_depend>python3-h5netcdf-pip</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
