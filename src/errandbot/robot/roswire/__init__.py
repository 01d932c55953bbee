"""What the ROS 1 and ROS 2 backends share: the site file, goal templates and conversions.

``site`` reads the site YAML (one schema, a ``Dialect`` per ROS generation), ``goals`` fills a
goal or request message from the site's template, ``convert`` turns poses, images and messages
into errandbot's data. The action log every backend keeps is ``errandbot.robot.common``.
Nothing here imports ROS: the messages come from the backend that calls.

Design decision: these were the ROS 1 backend's and moved here when the ROS 2 backend came,
so a site file, a goal template or an image conversion means the same on both. Rejected
alternative: a copy in each backend, which drifts.
"""
