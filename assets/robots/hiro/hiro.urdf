<?xml version="1.0"?>
<!-- Kawada HIRO (HiroNX), written by Grasp Studio from ../shared/docs/hiro.md (sections 1.1, 1.2):
     origins, axes and limits of the .dae kinematics_model, velocity limits from the .dae <speed>
     (rad/s), not the URDF converter's 0.5 placeholder. 15 body joints + 4 finger joints per hand.
     The JOINT5 x offset is -0.040 here (the .dae kinematics_model); the .dae visual node and NEXTAGE
     say -0.047. engine/robot overrides it with HiroModelOptions::joint5_offset_x_m.
     The hands have no speeds in the .dae: their velocity 1.0 rad/s is our placeholder.
     Visual geometry: boxes and cylinders sized like the real links (ours, approximate). -->
<robot name="HiroNX">
  <material name="white"><color rgba="0.92 0.92 0.90 1"/></material>
  <material name="grey"><color rgba="0.45 0.47 0.50 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <link name="WAIST">
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.2 0.28 0.1"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="CHEST_JOINT0" type="revolute">
    <parent link="WAIST"/>
    <child link="CHEST_JOINT0_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.844" upper="2.844" effort="100" velocity="2.268"/>
  </joint>
  <link name="CHEST_JOINT0_Link">
    <visual>
      <origin xyz="-0.02 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.22 0.2 0.46"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="HEAD_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/>
    <child link="HEAD_JOINT0_Link"/>
    <origin xyz="0 0 0.5695" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.22173" upper="1.22173" effort="100" velocity="2.61799"/>
  </joint>
  <link name="HEAD_JOINT0_Link">
    <visual>
      <origin xyz="0 0 0.0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="HEAD_JOINT1" type="revolute">
    <parent link="HEAD_JOINT0_Link"/>
    <child link="HEAD_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="1.22173" effort="100" velocity="4.36332"/>
  </joint>
  <link name="HEAD_JOINT1_Link">
    <visual>
      <origin xyz="0.01 0 0.08" rpy="0 0 0"/>
      <geometry><box size="0.14 0.18 0.14"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="LARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/>
    <child link="LARM_JOINT0_Link"/>
    <origin xyz="0 0.145 0.370296" rpy="-0.261799 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="1.53589" effort="100" velocity="3.00197"/>
  </joint>
  <link name="LARM_JOINT0_Link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="LARM_JOINT1" type="revolute">
    <parent link="LARM_JOINT0_Link"/>
    <child link="LARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.44346" upper="1.0472" effort="100" velocity="2.32129"/>
  </joint>
  <link name="LARM_JOINT1_Link">
    <visual>
      <origin xyz="0 0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0.095 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.08 0.07 0.25"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="LARM_JOINT2" type="revolute">
    <parent link="LARM_JOINT1_Link"/>
    <child link="LARM_JOINT2_Link"/>
    <origin xyz="0 0.095 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.75762" upper="0" effort="100" velocity="3.9968"/>
  </joint>
  <link name="LARM_JOINT2_Link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="-0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.04"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="LARM_JOINT3" type="revolute">
    <parent link="LARM_JOINT2_Link"/>
    <child link="LARM_JOINT3_Link"/>
    <origin xyz="-0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.87979" upper="1.8326" effort="100" velocity="2.61799"/>
  </joint>
  <link name="LARM_JOINT3_Link">
    <visual>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.2"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="LARM_JOINT4" type="revolute">
    <parent link="LARM_JOINT3_Link"/>
    <child link="LARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.235" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.74533" upper="1.74533" effort="100" velocity="4.36332"/>
  </joint>
  <link name="LARM_JOINT4_Link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.03" length="0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="-0.02 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.07"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="LARM_JOINT5" type="revolute">
    <parent link="LARM_JOINT4_Link"/>
    <child link="LARM_JOINT5_Link"/>
    <origin xyz="-0.04 0 -0.09" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="5.23599"/>
  </joint>
  <link name="LARM_JOINT5_Link">
    <visual>
      <origin xyz="-0.01 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.025 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.1 0.05"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="LHAND_JOINT0" type="revolute">
    <parent link="LARM_JOINT5_Link"/>
    <child link="LHAND_JOINT0_Link"/>
    <origin xyz="-0.0299 -0.033 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="100" velocity="1.0"/>
  </joint>
  <link name="LHAND_JOINT0_Link">
    <visual>
      <origin xyz="-0.02095 0 0" rpy="0 0 0"/>
      <geometry><box size="0.0419 0.012 0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="LHAND_JOINT1" type="revolute">
    <parent link="LHAND_JOINT0_Link"/>
    <child link="LHAND_JOINT1_Link"/>
    <origin xyz="-0.0419 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="100" velocity="1.0"/>
  </joint>
  <link name="LHAND_JOINT1_Link">
    <visual>
      <origin xyz="-0.01 0.0095 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.019 0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="LHAND_JOINT2" type="revolute">
    <parent link="LARM_JOINT5_Link"/>
    <child link="LHAND_JOINT2_Link"/>
    <origin xyz="-0.0299 0.033 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="100" velocity="1.0"/>
  </joint>
  <link name="LHAND_JOINT2_Link">
    <visual>
      <origin xyz="-0.02095 0 0" rpy="0 0 0"/>
      <geometry><box size="0.0419 0.012 0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="LHAND_JOINT3" type="revolute">
    <parent link="LHAND_JOINT2_Link"/>
    <child link="LHAND_JOINT3_Link"/>
    <origin xyz="-0.0419 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="100" velocity="1.0"/>
  </joint>
  <link name="LHAND_JOINT3_Link">
    <visual>
      <origin xyz="-0.01 -0.0095 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.019 0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="RARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/>
    <child link="RARM_JOINT0_Link"/>
    <origin xyz="0 -0.145 0.370296" rpy="0.261799 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="1.53589" effort="100" velocity="3.00197"/>
  </joint>
  <link name="RARM_JOINT0_Link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="RARM_JOINT1" type="revolute">
    <parent link="RARM_JOINT0_Link"/>
    <child link="RARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.44346" upper="1.0472" effort="100" velocity="2.32129"/>
  </joint>
  <link name="RARM_JOINT1_Link">
    <visual>
      <origin xyz="0 -0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 -0.095 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.08 0.07 0.25"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="RARM_JOINT2" type="revolute">
    <parent link="RARM_JOINT1_Link"/>
    <child link="RARM_JOINT2_Link"/>
    <origin xyz="0 -0.095 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.75762" upper="0" effort="100" velocity="3.9968"/>
  </joint>
  <link name="RARM_JOINT2_Link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="-0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.04"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="RARM_JOINT3" type="revolute">
    <parent link="RARM_JOINT2_Link"/>
    <child link="RARM_JOINT3_Link"/>
    <origin xyz="-0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.87979" upper="1.8326" effort="100" velocity="2.61799"/>
  </joint>
  <link name="RARM_JOINT3_Link">
    <visual>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.2"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="RARM_JOINT4" type="revolute">
    <parent link="RARM_JOINT3_Link"/>
    <child link="RARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.235" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.74533" upper="1.74533" effort="100" velocity="4.36332"/>
  </joint>
  <link name="RARM_JOINT4_Link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.03" length="0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="-0.02 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.07"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <joint name="RARM_JOINT5" type="revolute">
    <parent link="RARM_JOINT4_Link"/>
    <child link="RARM_JOINT5_Link"/>
    <origin xyz="-0.04 0 -0.09" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="5.23599"/>
  </joint>
  <link name="RARM_JOINT5_Link">
    <visual>
      <origin xyz="-0.01 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.025 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.1 0.05"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="RHAND_JOINT0" type="revolute">
    <parent link="RARM_JOINT5_Link"/>
    <child link="RHAND_JOINT0_Link"/>
    <origin xyz="-0.0299 -0.033 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="100" velocity="1.0"/>
  </joint>
  <link name="RHAND_JOINT0_Link">
    <visual>
      <origin xyz="-0.02095 0 0" rpy="0 0 0"/>
      <geometry><box size="0.0419 0.012 0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="RHAND_JOINT1" type="revolute">
    <parent link="RHAND_JOINT0_Link"/>
    <child link="RHAND_JOINT1_Link"/>
    <origin xyz="-0.0419 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="100" velocity="1.0"/>
  </joint>
  <link name="RHAND_JOINT1_Link">
    <visual>
      <origin xyz="-0.01 0.0095 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.019 0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="RHAND_JOINT2" type="revolute">
    <parent link="RARM_JOINT5_Link"/>
    <child link="RHAND_JOINT2_Link"/>
    <origin xyz="-0.0299 0.033 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="100" velocity="1.0"/>
  </joint>
  <link name="RHAND_JOINT2_Link">
    <visual>
      <origin xyz="-0.02095 0 0" rpy="0 0 0"/>
      <geometry><box size="0.0419 0.012 0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="RHAND_JOINT3" type="revolute">
    <parent link="RHAND_JOINT2_Link"/>
    <child link="RHAND_JOINT3_Link"/>
    <origin xyz="-0.0419 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="100" velocity="1.0"/>
  </joint>
  <link name="RHAND_JOINT3_Link">
    <visual>
      <origin xyz="-0.01 -0.0095 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.019 0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
</robot>
