# Stability maps of V2 on the wall 1.0 m from S (thesis §5.3, §5.5).
robot: ../../robots/v2.yaml
placement:
  distance_m: 1.0
surface:
  kind: wall
room:
  ceiling_height_m: 3.0
region:
  u_m: [-1.5, 1.5]
  v_m: [0.0, 2.8]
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
    centre_m: [0.0, 1.2]
    radius_m: 1.6
    rings: 30
    spokes: 72
