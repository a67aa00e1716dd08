# V1 grinding the floor in front of the unit, slider low.
robot: ../robots/v1.yaml
placement:
  slider_m: 0.9
surface:
  kind: ground
region:                 # ground coordinates = S's x and y (m)
  u_m: [0.55, 1.05]
  v_m: [-0.4, 0.4]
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
stroke: horizontal
