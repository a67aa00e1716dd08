# V1 over the floor in front of the base, slider at 0.9 m.
robot: ../../robots/v1.yaml
placement:
  slider_m: 0.9
surface:
  kind: ground
region:
  u_m: [0.4, 1.6]
  v_m: [-0.9, 0.9]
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
    kind: rect
    nu: 40
    nv: 40
