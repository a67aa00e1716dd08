# A 3 × 2 m ceiling bay 2.6 m above the floor of an open hall (no walls at its edges: the
# base may stand beyond them), cleared by V1 from a grid of base stops below it. Ceiling coordinates (the scenarios' ceiling frame):
# u towards the robot's rear (the robot faces u = 0), v to its left, origin at a corner (m).
# The base is holonomic: it keeps its heading and translates in both directions.
robot: ../../robots/v1.yaml
surface:
  kind: ceiling
  height_m: 2.6
  size_m: [3.0, 2.0]        # extent along u and v
keep_outs:                  # rectangles (u_m, v_m) or polygons (polygon_m)
  - name: lamp
    u_m: [1.35, 1.65]
    v_m: [0.85, 1.15]
room:
  side_walls: false         # true: walls along all four edges (collision planes)
corridor:                   # where S may stand, in ceiling coordinates (u, v of S)
  u_m: [0.0, 3.6]
  v_m: [0.0, 2.0]
candidates:
  slider_m: [1.4, 1.6, 1.675]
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
