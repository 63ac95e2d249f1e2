<!-- A free-flying servicer in MuJoCo's own format, read by `robot: {mjcf: ...}` through MuJoCo's
     parser (scenarios/mjcf_servicer.yaml). MJCF idioms on purpose: default classes, angles in
     degrees, and the arm's mass properties computed by MuJoCo from its geometry (aluminium
     capsules), so what spacehil uses is what MuJoCo compiled.
     Spacecraft: the bus (explicit inertial) with a star tracker welded to it; a 6-joint arm on
     the top face (end effector: the site `tool`); a solar array on a drive hinge (a jointed
     appendage, held still by the controller). -->
<mujoco model="mjcf_servicer">
  <compiler angle="degree" autolimits="true"/>
  <default>
    <joint type="hinge" limited="true" range="-170 170"/>
    <geom contype="0" conaffinity="0" rgba="0.8 0.8 0.85 1"/>
    <default class="link">
      <geom type="capsule" size="0.06" density="2700" rgba="0.95 0.55 0.1 1"/>
    </default>
  </default>
  <worldbody>
    <body name="bus" pos="0 0 0">
      <freejoint name="bus_free"/>
      <inertial pos="0 0 0" mass="800" diaginertia="1066.7 1066.7 1066.7"/>
      <geom type="box" size="1 1 1"/>
      <body name="star_tracker" pos="-0.6 0.6 1.05">
        <inertial pos="0 0 0.05" mass="4" diaginertia="0.01 0.01 0.01"/>
        <geom type="cylinder" size="0.08 0.05" pos="0 0 0.05"/>
      </body>
      <body name="shoulder" pos="0.5 0 1.0">
        <joint name="shoulder_yaw" axis="0 0 1"/>
        <geom class="link" fromto="0 0 0 0 0 0.3"/>
        <body name="upper_arm" pos="0 0 0.3">
          <joint name="shoulder_pitch" axis="0 1 0" range="-120 120"/>
          <geom class="link" fromto="0 0 0 0.9 0 0"/>
          <body name="forearm" pos="0.9 0 0">
            <joint name="elbow" axis="0 1 0" range="-150 150"/>
            <geom class="link" fromto="0 0 0 0.8 0 0"/>
            <body name="wrist_1" pos="0.8 0 0">
              <joint name="wrist_pitch" axis="0 1 0"/>
              <geom class="link" fromto="0 0 0 0.15 0 0" size="0.05"/>
              <body name="wrist_2" pos="0.15 0 0">
                <joint name="wrist_yaw" axis="0 0 1"/>
                <geom class="link" fromto="0 0 0 0.1 0 0" size="0.05"/>
                <body name="wrist_3" pos="0.1 0 0">
                  <joint name="wrist_roll" axis="1 0 0" limited="false"/>
                  <geom class="link" fromto="0 0 0 0.1 0 0" size="0.04"/>
                  <site name="tool" pos="0.12 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="solar_array" pos="0 -1.0 0">
        <joint name="array_drive" axis="0 1 0" limited="false"/>
        <geom type="box" size="0.35 0.75 0.01" pos="0 -0.8 0" density="500" rgba="0.1 0.2 0.6 1"/>
      </body>
    </body>
  </worldbody>
</mujoco>
