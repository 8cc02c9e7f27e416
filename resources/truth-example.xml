<?xml version="1.0" encoding="UTF-8"?>
<!--
  Example hidden truth of a simulated robot: a moderately bad Nao V6 (SimTruth::random(7, spl2012)).
  Format and meaning of every element: docs/simulation.md. Lengths in mm, angles in rad, pixels in
  px, as the attribute names say. hm-robot-sim renders from this; calibration code never reads it.
-->
<hm-truth version="1">
    <robot id="sim-7" field_preset="spl2012"/>
    <!-- Where the robot really stands (field frame): 76 mm and 2.6 deg off the nominal spot. -->
    <placement x_mm="-1215.2353319959861" y_mm="-74.524769078219947" heading_rad="0.044635929018419687"/>
    <!-- Where the team meant to put it: the own penalty mark, facing the opponent goal. -->
    <nominal-placement x_mm="-1200" y_mm="0" heading_rad="0"/>
    <!-- The kinematics the robot believes in (Nao nominal: tilts 1.2 / 39.7 deg). -->
    <nominal-geometry neck_height_mm="456.36000000000001">
        <mount camera="top" offset_x_mm="58.710000000000001" offset_y_mm="0" offset_z_mm="63.640000000000001" tilt_rad="0.020943951023931952" roll_rad="0" yaw_rad="0"/>
        <mount camera="bottom" offset_x_mm="50.710000000000001" offset_y_mm="0" offset_z_mm="17.739999999999998" tilt_rad="0.69289571304174891" roll_rad="0" yaw_rad="0"/>
    </nominal-geometry>
    <!-- True height of the neck joint above the ground: 1.9 mm higher than nominal. -->
    <neck height_mm="458.28377561556869"/>
    <!-- Servo errors: true yaw = reading + 0.8 deg; true pitch = reading + pitch-error(reading),
         here between -2.6 and +1.9 deg over the reachable range [-38.5, 29.5] deg. -->
    <servo yaw_error_rad="0.013987434322914282" encoder_noise_rad="0.0017453292519943296">
        <pitch-error centre_rad="-0.078539816339744883" sine_amplitude_rad="0.0027315908189324686" sine_period_rad="0.38752813084754267" sine_phase_rad="5.2308961591645371">
            <term power="0" coefficient_rad="0.02663916675692745"/>
            <term power="1" coefficient_rad="0.044930120289264422"/>
            <term power="2" coefficient_rad="-0.13702958120549713"/>
        </pitch-error>
    </servo>
    <!-- Detection noise a test may assume when it sets tolerances (informational). -->
    <detection pixel_noise_sigma_px="0.5"/>
    <!-- True lens and mount per camera. Top/bottom pitch offset = 0.6826 - 0.0156 rad = 38.2 deg
         (nominal 38.5). Barrel distortion moves the corners by about 20 px. -->
    <camera name="top" width_px="640" height_px="480" fx_px="611.20271130788763" fy_px="590.182030232324" u0_px="321.4289852091656" v0_px="236.17711183374402">
        <distortion model="per-axis-radial" k1u="-0.19222017944109154" k2u="-0.033921483860981379" k3u="-0.013289357694788229" k1v="-0.19781094704241964" k2v="-0.028065869919378927" k3v="-0.016906722193920802"/>
        <mount offset_x_mm="58.710000000000001" offset_y_mm="0" offset_z_mm="63.640000000000001" tilt_rad="0.015574207573935784" roll_rad="-0.0066836086357393038" yaw_rad="0.011594863537894826"/>
    </camera>
    <camera name="bottom" width_px="640" height_px="480" fx_px="604.04126109464733" fy_px="603.63161215027264" u0_px="319.50104340668321" v0_px="231.78499875012389">
        <distortion model="per-axis-radial" k1u="-0.15124671633063463" k2u="0.0064108378965440985" k3u="0.016936537076651076" k1v="-0.13281668991144172" k2v="0.066943333273385919" k3v="-0.022031836142546314"/>
        <mount offset_x_mm="50.710000000000001" offset_y_mm="0" offset_z_mm="17.739999999999998" tilt_rad="0.68263344744872567" roll_rad="0.017287899073459029" yaw_rad="0.017231730937531425"/>
    </camera>
    <!-- Picture degradation: sensor noise, optical blur, lighting gradient, vignetting, carpet texture. -->
    <imaging noise_sigma_grey="1.9031116664426966" blur_sigma_px="0.870889780802242" lighting_gradient_rel="0.035969675621382036" lighting_angle_rad="3.532626921546604" vignetting_rel="0.24869439800043577" carpet_texture_rel="0.047456064364491742"/>
    <!-- Other robots and the ball, uniformly on the field, none within 400 mm of the robot. -->
    <distractors>
        <robot x_mm="-2242.2894046773104" y_mm="-677.40130552016967" size_mm="275"/>
        <robot x_mm="2793.5008697434969" y_mm="618.24436579800704" size_mm="275"/>
        <ball x_mm="295.15252613066377" y_mm="-1218.1341532799129" size_mm="100"/>
    </distractors>
</hm-truth>
