# A 4.0 × 2.6 m wall with a 1.2 × 1.0 m window, cleared by V1 from several base stops.
# Wall coordinates: u along the wall from its left end (as the robot faces it), v up from
# the floor (m). The base is holonomic: it faces the wall and translates sideways.
robot: ../../robots/v1.yaml
surface:
  kind: wall
  width_m: 4.0
  height_m: 2.6
keep_outs:                  # rectangles (u_m, v_m) or polygons (polygon_m), see stair-wall.yaml
  - name: window
    u_m: [1.4, 2.6]
    v_m: [0.9, 1.9]
room:
  ceiling_height_m: 2.6     # the wall reaches the ceiling
  side_walls: true          # neighbouring walls at u = 0 and u = width
corridor:                   # where the base's centre S may stand
  distance_m: [1.0, 1.3]    # S to the wall
  lateral_m: [0.3, 3.7]     # along the wall (u)
  end_stops: pushed         # the first and last stops as near the wall's ends as still reach their share
candidates:
  distance_m: [1.14]        # the thesis's 0.75 m from the base front (README "Distance")
  slider_m: [0.5, 0.6, 1.1, 1.675]   # 0.5: the slider's bottom, for the strip next to the floor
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
