# The thesis §5.7 demo: V1 0.75 m from the wall, slider at h = 1.675 m, a 1.38 × 1.13 m
# rectangle inside the reachable circle, split zigzag. All lengths in m, forces in N.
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
  u_m: [-0.69, 0.69]
  v_m: [1.0, 2.13]
  overrun_m: 0.05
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
