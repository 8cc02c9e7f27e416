<?xml version="1.0" encoding="UTF-8"?>
<!-- The posture hm-agent ramps every joint to on taking over LoLA and holds while it
     runs: knees bent, arms down, head level. Stiffness moderate: enough to stand, little heat.
     Joints in LoLA's order; angles in radians, stiffness 0..1. -->
<posture name="stand">
    <joint name="HeadYaw" position_rad="0.00" stiffness="0.6"/>
    <joint name="HeadPitch" position_rad="0.00" stiffness="0.6"/>
    <joint name="LShoulderPitch" position_rad="1.57" stiffness="0.3"/>
    <joint name="LShoulderRoll" position_rad="0.15" stiffness="0.3"/>
    <joint name="LElbowYaw" position_rad="-1.57" stiffness="0.3"/>
    <joint name="LElbowRoll" position_rad="-0.10" stiffness="0.3"/>
    <joint name="LWristYaw" position_rad="0.00" stiffness="0.3"/>
    <joint name="LHipYawPitch" position_rad="0.00" stiffness="0.7"/>
    <joint name="LHipRoll" position_rad="0.00" stiffness="0.7"/>
    <joint name="LHipPitch" position_rad="-0.43" stiffness="0.7"/>
    <joint name="LKneePitch" position_rad="0.87" stiffness="0.7"/>
    <joint name="LAnklePitch" position_rad="-0.44" stiffness="0.7"/>
    <joint name="LAnkleRoll" position_rad="0.00" stiffness="0.7"/>
    <joint name="RHipRoll" position_rad="0.00" stiffness="0.7"/>
    <joint name="RHipPitch" position_rad="-0.43" stiffness="0.7"/>
    <joint name="RKneePitch" position_rad="0.87" stiffness="0.7"/>
    <joint name="RAnklePitch" position_rad="-0.44" stiffness="0.7"/>
    <joint name="RAnkleRoll" position_rad="0.00" stiffness="0.7"/>
    <joint name="RShoulderPitch" position_rad="1.57" stiffness="0.3"/>
    <joint name="RShoulderRoll" position_rad="-0.15" stiffness="0.3"/>
    <joint name="RElbowYaw" position_rad="1.57" stiffness="0.3"/>
    <joint name="RElbowRoll" position_rad="0.10" stiffness="0.3"/>
    <joint name="RWristYaw" position_rad="0.00" stiffness="0.3"/>
    <joint name="LHand" position_rad="0.00" stiffness="0.3"/>
    <joint name="RHand" position_rad="0.00" stiffness="0.3"/>
</posture>
