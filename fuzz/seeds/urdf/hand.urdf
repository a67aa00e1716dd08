<robot name="hand">
  <link name="base_link"><inertial><origin xyz="0 0 0.2"/><mass value="50"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.25 0 0"/><mass value="3"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.07" iyz="0" izz="0.07"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="tool"/>
  <joint name="slider" type="prismatic"><origin xyz="0.1 0 0"/><parent link="base_link"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="0.3"/></joint>
  <joint name="yaw" type="revolute"><origin xyz="0 0 0.2"/><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1.5"/></joint>
  <joint name="pitch" type="revolute"><origin xyz="0.5 0 0"/><parent link="l2"/><child link="l3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1.5"/></joint>
  <joint name="tool_joint" type="fixed"><origin xyz="0.4 0 0"/><parent link="l3"/><child link="tool"/></joint>
</robot>
