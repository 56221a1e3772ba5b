# Reach a point on a table, approaching from above, while the hand never goes below the table
# top: a site_in_halfspace task (the hand above the plane z = 0.60 m, with a velocity damper so
# the plane is approached smoothly) on a level of its own above the objectives. The robot holds
# its CoM 7 cm lower than standing (com_height), which alone would drag the hand below the table
# at the start; the constraint lifts the arm instead. The hand first goes up and forward, then
# down onto the table; the points on the table are 1.5 cm below its top (a hand pressing on it),
# so the constraint holds the hand on the surface, 1.5 cm from the point. docs/scenarios.md.
description: reach onto a table from above; the hand stays above the table top
duration: 12.0
simulation: physics
robot: ../models/hrp2like/hrp2like.xml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [0.55, -0.30, 0.80]}    # above the table
    - {t: 4.0, position: [0.75, -0.30, 0.585]}   # onto it
    - {t: 8.0, position: [0.90, -0.15, 0.585]}   # along it
controller:
  com_height: 0.74
  tasks:
    table_top:
      type: site_in_halfspace
      site: right_hand
      normal: [0, 0, 1]
      point: [0, 0, 0.60]
      min_distance: 0.0
      approach_time: 0.2
      response_time: 0.02
