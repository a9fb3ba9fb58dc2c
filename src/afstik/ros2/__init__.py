"""ROS 2's data formats: runs as rosbag2 bags, targets read from bags.

* [`export_run`][afstik.ros2.export.export_run] writes a run folder as a rosbag2 folder with MCAP
  storage (``/joint_states``, ``/target_pose``, ``/tool_pose``, ``/tf``,
  ``/afstik/error``, ``/afstik/kp``, ``/afstik/kd``; [`afstik.ros2.export`][afstik.ros2.export]);
* [`read_topic`][afstik.ros2.targets.read_topic] and [`bag_path`][afstik.ros2.targets.bag_path] read
  a recorded ``PoseStamped``, ``TransformStamped``, ``nav_msgs/Path`` or ``JointState`` topic into a
  desired path ([`afstik.ros2.targets`][afstik.ros2.targets]);
* [`afstik.ros2.messages`][afstik.ros2.messages] builds the messages,
  [`afstik.ros2.frames`][afstik.ros2.frames] the poses a run's bag carries.

Needs the ``ros2`` extra (``pip install 'afstik[ros2]'``: ``rosbags``, pure
Python, with the ROS 2 message definitions built in); no ROS installation.
"""

from afstik.ros2.export import ROSBAG2_VERSION, TOPICS, BagExport, export_run
from afstik.ros2.targets import TARGET_TYPES, JointReplay, RecordedTopic, bag_path, read_topic

__all__ = [
    "export_run",
    "BagExport",
    "TOPICS",
    "ROSBAG2_VERSION",
    "read_topic",
    "bag_path",
    "RecordedTopic",
    "JointReplay",
    "TARGET_TYPES",
]
