# V2 (7R, no slider) on the wall, 1.0 m from S.
robot: ../robots/v2.yaml
placement:
  distance_m: 1.0
surface:
  kind: wall
room:
  ceiling_height_m: 3.0
region:
  u_m: [-0.5, 0.5]
  v_m: [1.2, 2.1]
tool:
  overlap_m: 0.04
process:
  normal_force_n: 80
  friction_coefficient: 0.3
  torque_nm: 2.0
limits:
  tool_speed_m_s: 0.25
  critical_percent: 10
  static_percent: 25
  stop_distance_m: 0.03
  segment_m: 0.001
mode: optimal
split: auto
stroke: vertical
