# rosdep keys that rosdistro does not have (yet), for gearbox_sim_ros' package.xml.
# Use it (README, "In a ROS 2 workspace"):
#   echo "yaml file://$PWD/src/gearbox_sim_ros/rosdep/gearbox_sim_ros.yaml" \
#     | sudo tee /etc/ros/rosdep/sources.list.d/50-gearbox-sim-ros.list
#   rosdep update && rosdep install --from-paths src --ignore-src -y
# The pip package is installed at the version pinned in requirements.txt by hand
# if it matters: rosdep installs the newest.
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
  fedora:
    pip:
      packages: [mcap]
