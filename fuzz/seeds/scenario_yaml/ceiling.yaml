# V1 grinding a 2.6 m ceiling in front of the unit. The ceiling pushes down on the tool,
# which raises the ground reaction N (spec §9, eq. 4.2 slip corrected).
robot: ../robots/v1.yaml
placement:
  slider_m: 1.6
surface:
  kind: ceiling
  height_m: 2.6
region:                 # ceiling coordinates: x_C = −x_S (towards the rear), y_C = y_S (m)
  u_m: [-1.15, -0.55]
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
stroke: vertical
