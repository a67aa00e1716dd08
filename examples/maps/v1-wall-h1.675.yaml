# Stability maps of V1 on the wall (thesis §5.2, §5.4): slider at h = 1.675 m, wall 1.14 m
# from S (the thesis's 0.75 m from the base front). Polar grid of eq. 5.1 about the point
# of the wall level with the shoulder.
robot: ../../robots/v1.yaml
placement:
  distance_m: 1.14
  slider_m: 1.675
surface:
  kind: wall
room:
  ceiling_height_m: 3.0
region:
  u_m: [-1.4, 1.4]
  v_m: [0.3, 2.9]
process:
  normal_force_n: 80
  friction_coefficient: 0.3
  torque_nm: 2.0
limits:
  tool_speed_m_s: 0.25
  critical_percent: 25
  static_percent: 25
  stop_distance_m: 0.03
  segment_m: 0.001
map:
  accel_m_s2: 2.0
  grid:
    kind: polar
    centre_m: [0.0, 1.775]
    radius_m: 1.45
    rings: 30
    spokes: 72
