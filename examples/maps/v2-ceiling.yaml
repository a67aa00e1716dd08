# V2 under a 2.6 m ceiling.
robot: ../../robots/v2.yaml
surface:
  kind: ceiling
  height_m: 2.6
region:
  u_m: [-1.4, 0.6]
  v_m: [-1.0, 1.0]
placement: {}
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
