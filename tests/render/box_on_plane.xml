<!-- Test scene for the render module: a checkered floor, a light and a red box standing on it. -->
<mujoco model="box_on_plane">
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.5 0.5 0.5"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.55 0.58 0.6" rgb2="0.45 0.48 0.5"
             width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
  </asset>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="5 5 0.1" material="floor"/>
    <body name="box" pos="0 0 0.5">
      <freejoint/>
      <geom name="box" type="box" size="0.15 0.1 0.5" rgba="0.85 0.15 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
