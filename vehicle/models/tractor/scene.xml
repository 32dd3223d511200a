<mujoco model="tractor scene">
  <include file="tractor.xml"/>
  <statistic center="1 0 0.6" extent="4"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20" offwidth="1280" offheight="720"/>
  </visual>
  <worldbody>
    <light pos="0 0 6" dir="0 0 -1" directional="true"/>
  </worldbody>
</mujoco>
