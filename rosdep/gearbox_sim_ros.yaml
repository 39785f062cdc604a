# rosdep keys that rosdistro does not have (yet), for gearbox_sim_ros' package.xml.
# Use it (README, "In a ROS 2 workspace"):
#   echo "yaml file://$PWD/src/gearbox_sim_ros/rosdep/gearbox_sim_ros.yaml" \
#     | sudo tee /etc/ros/rosdep/sources.list.d/50-gearbox-sim-ros.list
#   rosdep update && rosdep install --from-paths src --ignore-src -y
# The pip packages are installed at the versions pinned in requirements.txt by hand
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
python3-dask-pip:
  debian:
    pip:
      packages: [dask]
  ubuntu:
    pip:
      packages: [dask]
  fedora:
    pip:
      packages: [dask]
python3-distributed-pip:
  debian:
    pip:
      packages: [distributed]
  ubuntu:
    pip:
      packages: [distributed]
  fedora:
    pip:
      packages: [distributed]
python3-xarray-pip:
  debian:
    pip:
      packages: [xarray]
  ubuntu:
    pip:
      packages: [xarray]
  fedora:
    pip:
      packages: [xarray]
python3-pyarrow-pip:
  debian:
    pip:
      packages: [pyarrow]
  ubuntu:
    pip:
      packages: [pyarrow]
  fedora:
    pip:
      packages: [pyarrow]
python3-h5netcdf-pip:
  debian:
    pip:
      packages: [h5netcdf]
  ubuntu:
    pip:
      packages: [h5netcdf]
  fedora:
    pip:
      packages: [h5netcdf]
python3-foxglove-sdk-pip:
  debian:
    pip:
      packages: [foxglove-sdk]
  ubuntu:
    pip:
      packages: [foxglove-sdk]
  fedora:
    pip:
      packages: [foxglove-sdk]
