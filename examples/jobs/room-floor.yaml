# A 3 × 2 m floor area cleared by V1 standing on the floor behind it. Floor coordinates (the
# scenarios' ground frame): u along the robot's forward direction x_S, v to its left, origin
# at the area's near right corner (m). The base keeps its heading and starts at the far end:
# each row of stops grinds the floor ahead of the base's front face and the base then backs
# away by one row, so it only ever stands and drives on floor still to be ground (the last
# row stands behind the area's near edge u = 0).
robot: ../../robots/v1.yaml
surface:
  kind: floor
  size_m: [3.0, 2.0]        # extent along u and v
keep_outs:                  # rectangles only; the base may drive over them (a drain cover)
  - name: drain
    u_m: [1.35, 1.65]
    v_m: [0.85, 1.15]
room:
  ceiling_height_m: 2.6
corridor:                   # where S may stand, in floor coordinates (u, v of S)
  u_m: [-1.5, 3.0]
  v_m: [0.0, 2.0]
candidates:
  slider_m: [0.6, 0.9, 1.2]
tool:
  disc_diameter_m: 0.2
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
base:                       # the holonomic base (mecanum wheels), proposed values
  drive_speed_m_s: 0.3
  drive_accel_m_s2: 0.5
  estop_decel_m_s2: 1.0
  setup_time_s: 20          # per base stop (stabilisers down and up)
