# A scenario where the limits bind: a strict criit calline, a hard push, a fast tool and a
# short stopping distance on V2's wall. The direction rules split the zigzag, the critical
# lines cap accelerations and the emergency-stop caps bind the speed.
robot: ../robots/v1.yaml
placement:
  distance_m: 2.14
  lateral_m: 0.0
  slider_m: 1.675
surface:
  kind: wall
room:
  ceiling_height_m: 3.0
region:
  u_m: [-0.69, 0.69]
  v_m: [1.1, 2.13]
tool:
  overlap_m: 0.04
process:
  normal_force_n: 120
  friction_coefficient: 0.6
  torque_nm: 4.0
limits:
  tool_speed_m_s: 0.6
  critical_percent: 30
  static_percent: 25
  stop_distance_m: 0.01
  segment_m: 0.001
mode: optimal
split: auto
stroke: vertical
map:
  accel_m_s2: 2.0
