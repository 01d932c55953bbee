"""The ROS 2 robot backend (``--robot ros2``): the same errand drives a Nav2 robot.

``Ros2Robot`` implements the ``Robot`` protocol over a ROS 2 graph. Navigation sends one Nav2
``nav2_msgs/action/NavigateToPose`` goal per walking leg of the route, in the floor's map frame
with the place's pose, and shows Nav2's feedback (distance remaining, recoveries, time left) as
progress; a floor change runs the site's elevator procedure (actions and services). The camera
is the first ``sensor_msgs/msg/Image`` or ``CompressedImage`` stamped after the request (sensor
data QoS, so a best-effort camera driver matches), speech a ``std_msgs/msg/String`` topic, and
every other skill an action or service named in the site YAML (``data/ros2_eng2.yaml``, the
same schema as ROS 1's, read through ``errandbot.robot.roswire``).

Design decision: a ROS 2 goal id is a UUID, so the runtime's idempotency key (``run:step``,
``run:step#2`` after a failure, ``/leg`` for each leg) is turned into a name-based UUID (version
5, ``graph.goal_uuid``): the same key always names the same goal, a server's log can be checked
against the key, and the log keeps both. Rejected alternative: letting rclpy pick random UUIDs
and carrying the key in a goal field, which a stock Nav2 goal has no field for.

rclpy comes from the PyPI wheels of ROS 2 Jazzy (``scripts/ros2-deps.sh``; nav2_msgs and
errandbot_msgs are built there from ``interfaces/``), imported only inside ``connect()``. The
first ``connect()`` of a process starts its one rclpy node (one DDS participant, spun on an
executor thread, ``graph.shared_node``); each robot opens its own clients and topics on it and
closes them in ``disconnect()``. Rejected: a node per robot, a participant (and its discovery
and threads) for every run a server starts.
"""

from errandbot.robot.ros2.backend import Ros2Robot
from errandbot.robot.ros2.graph import (
    DISTRO,
    GraphNode,
    goal_uuid,
    import_ros2,
    message_class,
    shared_node,
    status_name,
)

__all__ = ["DISTRO", "GraphNode", "Ros2Robot", "goal_uuid", "import_ros2", "message_class",
           "shared_node", "status_name"]
