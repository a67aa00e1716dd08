# wall.yaml's placement and limits on a region that is not a rectangle: the 1.38 × 1.13 m
# area with its top right corner cut by a stair's slope, a diagonal pipe crossing it and a
# socket. The passes are clipped to what is left, the disc kept a radius from every edge
# but the outline's sides on the bounding box. All lengths in m, forces in N.
robot: ../robots/v1.yaml
placement:
  distance_m: 1.14        # S to the wall: the thesis's 0.75 m from the base front (0.39 m ahead of S)
  lateral_m: 0.0          # where the robot's centre line meets the wall, in wall x (m)
  slider_m: 1.675         # V1 slider height, or "free"
surface:
  kind: wall
room:
  ceiling_height_m: 3.0
region:                   # wall coordinates: x_W to the robot's right, y_W up (m)
  # The outline, [u, v] vertices (either orientation); u_m/v_m with it would clip it.
  polygon_m: [[-0.69, 1.0], [0.69, 1.0], [0.69, 1.75], [0.25, 2.13], [-0.69, 2.13]]
  keep_outs_m:              # cut out; may reach over the outline's edge
    - [[-0.80, 1.30], [-0.72, 1.30], [0.10, 2.25], [0.02, 2.25]]   # a pipe, 8 cm wide, rising to the right
    - [[0.35, 1.20], [0.45, 1.20], [0.45, 1.28], [0.35, 1.28]]      # a socket
tool:
  disc_diameter_m: 0.2
  overlap_m: 0.04
process:
  normal_force_n: 80
  friction_coefficient: 0.3
  torque_nm: 2.0
limits:
  tool_speed_m_s: 0.25    # V_tmax
  critical_percent: 10    # λ_DC
  static_percent: 25
  stop_distance_m: 0.03
  segment_m: 0.001        # Δs
mode: optimal
split: auto
stroke: vertical
