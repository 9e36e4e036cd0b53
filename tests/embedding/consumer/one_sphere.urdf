<?xml version="1.0"?>
<!-- The smallest spherized robot: a base and one revolute link carrying a 5 cm sphere 0.3 m out. -->
<robot name="one_sphere">
  <link name="base"/>
  <link name="arm">
    <collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="1"/>
  </joint>
</robot>
