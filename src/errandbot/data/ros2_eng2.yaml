# ROS 2 wiring of the eng2 robot for the ros2 backend (`robot = "ros2"`), and what
# `errandbot sim-ros2` serves: Nav2's NavigateToPose for driving, errandbot_msgs/action/Skill
# (built by scripts/ros2-deps.sh) for the skills. Same schema as the ROS 1 file (ros_eng2.yaml),
# with ROS 2 type names (pkg/action/Name, pkg/srv/Name, pkg/msg/Name). See docs/ros.md.
#
# Placeholders in goal fields: {here} {floor} {frame} {x} {y} {z} {yaw} (degrees) {qx} {qy} {qz}
# {qw} {pose} (a whole Pose/PoseStamped field) {key} {goal_id} {args_json} {arg}, and the call's
# own arguments ({item} for pick, buy and place, {target} for open, close and place, {person}
# for pass, find_person, greet, follow and guide, {thing} for find, observe, count and bring,
# {question} for answer, {place} for follow, guide and bring); {view} for camera.look;
# {from_floor} {to_floor} {start} {end} for elevator steps.
# errandbot_msgs/action/Skill: goal: skill, target, place, pose (PoseStamped), args_json;
#   result: success, message, detail_json; feedback: state.

version: 1
world: eng2
node: errandbot                 # this process's node name (made unique with a suffix)
server_timeout: 5               # seconds to wait for an action server, service or listener
                                # (a step may set its own server_timeout)

navigation:
  action: /navigate_to_pose     # Nav2's bt_navigator
  type: nav2_msgs/action/NavigateToPose
  timeout: 300                  # a goal not done by then is cancelled and the step fails
  frames: {}                    # floor -> frame id, if your maps are not named like the world's

pose:                           # where the robot is when it connects (nearest spot)
  topic: /amcl_pose             # geometry_msgs/msg/PoseWithCovarianceStamped (AMCL)
  timeout: 2

elevator:                       # run in order for every floor change on a route
  - name: call                  # press the call button at the boarding spot
    service: /errandbot/elevator/call
    type: std_srvs/srv/Trigger
    timeout: 60
  - name: ride                  # board, ride to the other floor, get off
    action: /errandbot/elevator/ride
    type: errandbot_msgs/action/Skill
    timeout: 180
    goal:
      skill: ride_elevator
      target: "{to_floor}"
      place: "{start}"
      pose: "{pose}"
      args_json: "{args_json}"

camera:
  topic: /head_camera/rgb/image_raw
  type: sensor_msgs/msg/Image   # or sensor_msgs/msg/CompressedImage (.../compressed)
  timeout: 10                   # for a frame stamped after the request
  look:                         # point the head at the skill's view ("menu", "container")
    action: /errandbot/look
    type: errandbot_msgs/action/Skill
    timeout: 10
    goal: {skill: look, target: "{view}", place: "{here}", pose: "{pose}"}

speech:
  topic: /errandbot/say         # std_msgs/msg/String
  buy: "Could I have {item}, please?"

skills:
  open:
    action: /errandbot/open
    type: errandbot_msgs/action/Skill
    goal: {skill: open, target: "{target}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  close:
    action: /errandbot/close
    type: errandbot_msgs/action/Skill
    goal: {skill: close, target: "{target}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  pick:
    action: /errandbot/pick
    type: errandbot_msgs/action/Skill
    goal: {skill: pick, target: "{item}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  place:
    action: /errandbot/place
    type: errandbot_msgs/action/Skill
    goal: {skill: place, target: "{target}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  pass:
    action: /errandbot/pass
    type: errandbot_msgs/action/Skill
    goal: {skill: pass, target: "{person}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  buy:
    action: /errandbot/buy
    type: errandbot_msgs/action/Skill
    timeout: 300
    goal: {skill: buy, target: "{item}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  find:
    action: /errandbot/find
    type: errandbot_msgs/action/Skill
    goal: {skill: find, target: "{thing}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  find_person:
    action: /errandbot/find_person
    type: errandbot_msgs/action/Skill
    goal: {skill: find_person, target: "{person}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  greet:
    action: /errandbot/greet
    type: errandbot_msgs/action/Skill
    goal: {skill: greet, target: "{person}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  answer:
    action: /errandbot/answer
    type: errandbot_msgs/action/Skill
    goal: {skill: answer, target: "{question}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  observe:
    action: /errandbot/observe
    type: errandbot_msgs/action/Skill
    goal: {skill: observe, target: "{thing}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  count:
    action: /errandbot/count
    type: errandbot_msgs/action/Skill
    goal: {skill: count, target: "{thing}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  follow:
    action: /errandbot/follow
    type: errandbot_msgs/action/Skill
    timeout: 600
    goal: {skill: follow, target: "{person}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  guide:
    action: /errandbot/guide
    type: errandbot_msgs/action/Skill
    timeout: 600
    goal: {skill: guide, target: "{person}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
  bring:
    action: /errandbot/bring
    type: errandbot_msgs/action/Skill
    timeout: 600
    goal: {skill: bring, target: "{thing}", place: "{here}", pose: "{pose}",
           args_json: "{args_json}"}
