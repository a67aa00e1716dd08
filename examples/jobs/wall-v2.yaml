# V2 (7R, no slider) clearing a 3.0 × 2.4 m wall with a door-side socket strip: one level,
# as many base stops as its reach needs. Wall coordinates as in room-wall.yaml.
robot: ../../robots/v2.yaml
surface:
  kind: wall
  width_m: 3.0
  height_m: 2.4
keep_outs:
  - name: socket
    u_m: [0.5, 0.6]
    v_m: [0.3, 0.4]
room:
  ceiling_height_m: 2.4
  side_walls: true
corridor:
  distance_m: [0.9, 1.1]
  lateral_m: [0.3, 2.7]
candidates:
  distance_m: [1.0]         # as examples/wall-v2.yaml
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
base:
  drive_speed_m_s: 0.3
  drive_accel_m_s2: 0.5
  estop_decel_m_s2: 1.0
  setup_time_s: 20
