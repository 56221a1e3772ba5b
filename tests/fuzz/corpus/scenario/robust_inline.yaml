duration: 3.0
simulation:
  mode: physics
  seed: 7
  model_errors:
    mass:
      - {body: chest, scale: 1.10}
      - {body: all, random: [0.95, 1.05]}
    com_shift:
      - {body: chest, offset: [0.02, 0.0, 0.0]}
    friction: 0.8
    torque_limits: 0.9
  delay: 1
  sensor_noise: {q: 1.0e-3, v: 1.0e-2, base_position: 1.0e-3, base_velocity: 1.0e-2}
  torque_noise: {absolute: 0.5, relative: 0.02}
hand_target:
  site: left_hand
  waypoints:
    - {t: 0.0, position: [0.8, 0.3, 0.8]}
    - {t: 1.0, position: [1.0, 0.3, 0.9]}
pushes:
  - {t: 1.5, impulse: [5, -5, 0], site: head}
  - {t: 0.5, impulse: [0, 5, 0]}
controller:
  preview_intervals: 8
  step_duration: 0.8
  tasks: {capturability: {enabled: true}, hand: {kp: 20}}
