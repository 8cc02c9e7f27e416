<?xml version="1.0" encoding="UTF-8"?>
<!-- The crouch hm-agent goes to on `stop` before it ramps every stiffness to zero: the
     robot rests on its feet, knees fully bent, and cannot fall when its joints go limp.
     Stiffness is the one held while moving there.
     Joints in LoLA's order; angles in radians, stiffness 0..1. -->
<posture name="sit">
    <joint name="HeadYaw" position_rad="0.00" stiffness="0.6"/>
    <joint name="HeadPitch" position_rad="0.30" stiffness="0.6"/>
    <joint name="LShoulderPitch" position_rad="1.40" stiffness="0.3"/>
    <joint name="LShoulderRoll" position_rad="0.25" stiffness="0.3"/>
    <joint name="LElbowYaw" position_rad="-1.57" stiffness="0.3"/>
    <joint name="LElbowRoll" position_rad="-0.10" stiffness="0.3"/>
    <joint name="LWristYaw" position_rad="0.00" stiffness="0.3"/>
    <joint name="LHipYawPitch" position_rad="0.00" stiffness="0.5"/>
    <joint name="LHipRoll" position_rad="0.00" stiffness="0.5"/>
    <joint name="LHipPitch" position_rad="-0.70" stiffness="0.5"/>
    <joint name="LKneePitch" position_rad="2.11" stiffness="0.5"/>
    <joint name="LAnklePitch" position_rad="-1.18" stiffness="0.5"/>
    <joint name="LAnkleRoll" position_rad="0.00" stiffness="0.5"/>
    <joint name="RHipRoll" position_rad="0.00" stiffness="0.5"/>
    <joint name="RHipPitch" position_rad="-0.70" stiffness="0.5"/>
    <joint name="RKneePitch" position_rad="2.11" stiffness="0.5"/>
    <joint name="RAnklePitch" position_rad="-1.18" stiffness="0.5"/>
    <joint name="RAnkleRoll" position_rad="0.00" stiffness="0.5"/>
    <joint name="RShoulderPitch" position_rad="1.40" stiffness="0.3"/>
    <joint name="RShoulderRoll" position_rad="-0.25" stiffness="0.3"/>
    <joint name="RElbowYaw" position_rad="1.57" stiffness="0.3"/>
    <joint name="RElbowRoll" position_rad="0.10" stiffness="0.3"/>
    <joint name="RWristYaw" position_rad="0.00" stiffness="0.3"/>
    <joint name="LHand" position_rad="0.00" stiffness="0.3"/>
    <joint name="RHand" position_rad="0.00" stiffness="0.3"/>
</posture>
