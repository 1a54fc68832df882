<?xml version="1.0"?>
<!-- industrial_6r: a generic industrial-type 6R arm of the ~1.6 m-reach, ~200 kg-arm class
     (the class of the KUKA KR 16 or the ABB IRB 2600: reach 1.6 to 1.65 m to the wrist centre,
     arm mass 220 to 280 kg, payload 12 to 20 kg). It is NOT a model of any product: the
     dimensions are round values of that class, the masses and inertias are estimates.

     Kinematics (zero pose: upper arm vertical, forearm horizontal along +x, flange facing +x):
       A1 about z at the floor; A2 about y at (0.26, 0, 0.675) (base height 0.675 m, shoulder
       offset 0.26 m); upper arm 0.68 m along z to A3 (about y); forearm 0.67 m along x with a
       0.035 m offset above A3, A4 (about x) 0.30 m along it; a spherical wrist: the axes of A4,
       A5 (about y) and A6 (about x) meet at the wrist centre (0.93, 0, 1.39) at zero; flange
       (tool0, z out of the flange) 0.158 m beyond the wrist centre. Reach to the wrist centre
       0.26 + 0.68 + 0.67 = 1.61 m (a1 + a2 + d4; the offset 0.035 m aside).
     Joint limits of such arms (this file's zero): A1 +-185 deg, A2 -65..+125 deg, A3
       -210..+65 deg, A4 +-350 deg, A5 +-130 deg, A6 +-350 deg.
     Masses and inertias: each link a solid box or cylinder of its size (aluminium castings
       with their motors and gears lumped in), the inertia of that solid about its centre of
       mass: base 40 kg (fixed), column 75, upper arm 45, forearm housing with the wrist motors
       40, forearm tube 15, wrist 7, flange 1 kg: 223 kg in all, 183 kg moving.
       box a x b x c: Ixx = m (b^2 + c^2) / 12, ...; cylinder radius r, length L along x:
       Ixx = m r^2 / 2, Iyy = Izz = m (3 r^2 + L^2) / 12.
     Joint stiffness: none here; the catalog entry's values are NOMINAL (not identified). -->
<robot name="industrial_6r">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="40.0"/>
      <!-- box 0.55 x 0.55 x 0.25 -->
      <inertia ixx="1.21667" ixy="0" ixz="0" iyy="1.21667" iyz="0" izz="2.01667"/>
    </inertial>
  </link>
  <link name="link_1">
    <inertial>
      <origin xyz="0.08 0 0.40" rpy="0 0 0"/>
      <mass value="75.0"/>
      <!-- box 0.45 x 0.50 x 0.55 -->
      <inertia ixx="3.45313" ixy="0" ixz="0" iyy="3.15625" iyz="0" izz="2.82813"/>
    </inertial>
  </link>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.34" rpy="0 0 0"/>
      <mass value="45.0"/>
      <!-- box 0.16 x 0.22 x 0.85 (the arm and its bosses) -->
      <inertia ixx="2.89088" ixy="0" ixz="0" iyy="2.80538" iyz="0" izz="0.27750"/>
    </inertial>
  </link>
  <link name="link_3">
    <inertial>
      <origin xyz="0.05 0 0.035" rpy="0 0 0"/>
      <mass value="40.0"/>
      <!-- box 0.45 x 0.25 x 0.25 (the housing, the A4 to A6 motors behind A3) -->
      <inertia ixx="0.41667" ixy="0" ixz="0" iyy="0.88333" iyz="0" izz="0.88333"/>
    </inertial>
  </link>
  <link name="link_4">
    <inertial>
      <origin xyz="0.185 0 0" rpy="0 0 0"/>
      <mass value="15.0"/>
      <!-- cylinder r 0.07, L 0.37 along x -->
      <inertia ixx="0.03675" ixy="0" ixz="0" iyy="0.18950" iyz="0" izz="0.18950"/>
    </inertial>
  </link>
  <link name="link_5">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="7.0"/>
      <!-- box 0.16 x 0.14 x 0.12 -->
      <inertia ixx="0.01983" ixy="0" ixz="0" iyy="0.02333" iyz="0" izz="0.02637"/>
    </inertial>
  </link>
  <link name="link_6">
    <inertial>
      <origin xyz="0.063 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <!-- cylinder r 0.05, L 0.03 along x -->
      <inertia ixx="0.00125" ixy="0" ixz="0" iyy="0.00070" iyz="0" izz="0.00070"/>
    </inertial>
  </link>
  <link name="tool0"/>
  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.22886" upper="3.22886" effort="1500" velocity="2.7"/>
  </joint>
  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.26 0 0.675" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.13446" upper="2.18166" effort="1500" velocity="2.7"/>
  </joint>
  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.68" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.66519" upper="1.13446" effort="800" velocity="2.7"/>
  </joint>
  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.30 0 0.035" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.10865" upper="6.10865" effort="250" velocity="5.9"/>
  </joint>
  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.37 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.26893" upper="2.26893" effort="250" velocity="5.9"/>
  </joint>
  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.10865" upper="6.10865" effort="120" velocity="8.0"/>
  </joint>
  <joint name="joint_flange" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0.078 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
