# Turning: a right-hand target 2 m directly behind the start. The footsteps turn towards it
# (controller.turning) and the torso follows the feet (torso_orientation reference: heading),
# so the robot turns round and walks there facing it. Acceptance (tests/experiment): reached
# within 10 s, the torso's yaw within 0.3 rad of the direction to the target on arrival.
description: "Turning: hand target 2 m behind, reached within 10 s facing it"
duration: 15.0
simulation: physics
robot: ../models/hrp2like/hrp2like.xml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [-2.0, 0.0, 0.8]}
controller:
  gait: adaptive
  turning: true
  tasks:
    angular_momentum: {enabled: true}
    torso_orientation: {reference: heading}
    walk: {type: walk_velocity, approach_speed: 0.5}
