"""The ROS 1 robot backend: the same errand drives a real robot through ``move_base`` and actions.

``Ros1Robot`` implements the ``Robot`` protocol over a ROS master. Navigation sends one
``move_base_msgs/MoveBaseAction`` goal per walking leg of the route, in the floor's map frame with
the place's pose (yaw degrees -> quaternion), and runs the site's elevator procedure (a list of
actions and services) for each floor change. The camera is the latest ``sensor_msgs/Image`` or
``CompressedImage`` stamped after the request; speech is a ``std_msgs/String`` topic; every other
skill (pick, place, pass, open, close, buy, find) maps, in the site YAML (``data/ros_eng2.yaml``,
documented in ``docs/ros.md``), to an action server or a service whose goal fields are filled
from the call's arguments, so a lab wires its own manipulation stack without code.

Design decision: skills without a lab-specific type use one action type of our own,
``errandbot_msgs/SkillAction`` (goal: skill, target, place, pose, args_json; result: success,
message, detail_json), whose Python classes are generated at run time by ``genpy`` from the
definition below, on both sides, so no catkin workspace is needed and both sides agree on the
md5 sum. Being an actionlib action, each call gets a goal id (the runtime's idempotency key),
a status, cancellation and a check that the server is there. Rejected alternatives: JSON on
``std_msgs/String`` topics, which have no goal ids, no status, no cancel and cannot tell a
missing server from a slow one; and reusing an unrelated packaged action type (say
``tf2_msgs/LookupTransformAction``) for its string fields, which would mislead anyone reading
the wiring. Any other type a lab has (``pkg/NameAction``, ``pkg/Name`` services) is imported by
name.

The backend keeps the action log every backend shares (``robot.common.ActionLog``): an action
called again with a key already logged as done is not sent again; the logged result comes back
with ``replayed: True``, and a retry after a failure goes under a new goal id (``KEY#2``). ROS is
imported only inside ``connect()`` (Debian's pure-Python modules are appended to ``sys.path`` if
the interpreter cannot see them), and every connection is opened there too.

The package follows those concerns: ``messages`` (importing ROS, the message classes and the
generated ``SkillAction``) and ``backend`` (``Ros1Robot``); what the ROS 2 backend shares with it
lives in ``errandbot.robot.roswire``: ``convert`` (poses, images and messages as data), ``site``
(the site file, read here in the ``ROS1`` dialect) and ``goals`` (filling a goal from the site's
template).
"""

from errandbot.robot.ros1.backend import Ros1Robot
from errandbot.robot.ros1.messages import (
    ROS_DIST_PACKAGES,
    SKILL_ACTION,
    import_ros,
    message_class,
    skill_action_classes,
)
from errandbot.robot.roswire.convert import (
    image_msg_to_pil,
    msg_to_dict,
    pil_to_compressed_msg,
    pil_to_image_msg,
    quaternion_to_yaw,
    yaw_to_quaternion,
)
from errandbot.robot.roswire.goals import fill_message
from errandbot.robot.roswire.site import (
    DEFAULT_SITE,
    SKILLS,
    Endpoint,
    SiteConfig,
    load_site,
    read_site_data,
    site_for,
)

__all__ = [
    "DEFAULT_SITE",
    "ROS_DIST_PACKAGES",
    "SKILLS",
    "SKILL_ACTION",
    "Endpoint",
    "Ros1Robot",
    "SiteConfig",
    "fill_message",
    "image_msg_to_pil",
    "import_ros",
    "load_site",
    "message_class",
    "msg_to_dict",
    "pil_to_compressed_msg",
    "pil_to_image_msg",
    "quaternion_to_yaw",
    "read_site_data",
    "site_for",
    "skill_action_classes",
    "yaw_to_quaternion",
]
