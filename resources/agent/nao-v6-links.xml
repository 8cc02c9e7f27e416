<?xml version="1.0" encoding="UTF-8"?>
<!-- The Nao V6's nominal kinematic chain, mm, from which hm-agent computes each frame's camera
     height: torso origin to the neck and hips, the leg links, the cameras' optical centres from
     the head yaw/pitch axes (x forward, y left, z up). A robot whose measured links differ gets
     its own copy (hm-agent --links FILE). -->
<nao-links robot="Nao V6">
    <link name="NeckOffsetZ" mm="126.5"/>
    <link name="HipOffsetY" mm="50"/>
    <link name="HipOffsetZ" mm="85"/>
    <link name="ThighLength" mm="100"/>
    <link name="TibiaLength" mm="102.9"/>
    <link name="FootHeight" mm="45.19"/>
    <camera name="top" x_mm="58.71" y_mm="0" z_mm="63.64"/>
    <camera name="bottom" x_mm="50.71" y_mm="0" z_mm="17.74"/>
</nao-links>
