"""Launch the gearbox_sim node with the package's parameter file.

For machines with a ROS 2 install (launch and launch_ros are not available as
wheels). Examples::

    ros2 launch gearbox_sim_ros gearbox_sim.launch.py
    ros2 launch gearbox_sim_ros gearbox_sim.launch.py scenario_file:=/path/to/scenario.yaml
    ros2 launch gearbox_sim_ros gearbox_sim.launch.py params_file:=/path/to/my_params.yaml

The package's parameter file has the top-level key ``/**``, so it applies to
the node in any ``namespace``; a file of your own needs ``/**`` too (or the
fully qualified node name, e.g. ``/line1/gearbox_sim``), else ROS ignores it
silently.
"""

# ruff: noqa: I001 - launch/ here is this folder to ruff, but the imports are the ROS packages
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare


def generate_launch_description() -> LaunchDescription:
    default_params = PathJoinSubstitution(
        [FindPackageShare("gearbox_sim_ros"), "config", "gearbox_sim_node.yaml"]
    )
    arguments = [
        DeclareLaunchArgument(
            "params_file",
            default_value=default_params,
            description="parameter file of the node (/**: ros__parameters: ...)",
        ),
        DeclareLaunchArgument(
            "namespace", default_value="", description="namespace of the node and its topics"
        ),
        DeclareLaunchArgument(
            "scenario_file",
            default_value="",
            description="fault scenario YAML to start with (empty = none)",
        ),
    ]
    node = Node(
        package="gearbox_sim_ros",
        executable="gearbox_sim_node",
        name="gearbox_sim",
        namespace=LaunchConfiguration("namespace"),
        parameters=[
            LaunchConfiguration("params_file"),
            {"scenario_file": LaunchConfiguration("scenario_file")},
        ],
        output="screen",
        emulate_tty=True,
    )
    return LaunchDescription([*arguments, node])
