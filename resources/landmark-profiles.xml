<?xml version="1.0" encoding="UTF-8"?>
<!--
  Landmark profiles: what recognition accepts as a goal post, a ball, a field border line and an
  L-corner (format and quantities: docs/colour.md, schema: landmark-profiles.xsd).

  classes: the colour classes a landmark's pixels have (several: one blob of any of them, so a
  black-and-white ball is one blob). Each <limit> bounds one measured quantity; a candidate that
  breaks a limit is rejected and says which, with the measured value. Limits on quantities that
  need the camera view (horizon, ground distance, expected size) are skipped when the frame has no
  head angles. Pixel limits are for 640x480 frames. The horizon comes from the recorded head
  angles and the nominal head geometry, which an uncalibrated servo can put a few degrees off
  (about 11 px per degree): the horizon limits leave that margin.

  This file is for yellow goals (SPL 2012); landmark-profiles-white-goals.xml is for white goals.
-->
<hmanager-landmark-profiles version="1" field_class="field" ground_classes="field line">
  <landmark name="field-border" kind="field-border" classes="field">
    <limit quantity="points" min="8"/>
    <limit quantity="inlier_share" min="0.3"/>
    <limit quantity="length_px" min="60"/>
    <limit quantity="residual_px" max="2"/>
    <limit quantity="above_share" max="0.1"/>
    <limit quantity="below_horizon_px" min="-60"/>
    <limit quantity="angle_to_horizon_deg" max="60"/>
  </landmark>

  <landmark name="goal-post" kind="goal-post" classes="goal" size_mm="100" height_mm="800">
    <limit quantity="area_px" min="20"/>
    <limit quantity="width_px" min="2"/>
    <limit quantity="aspect" min="1.5"/>
    <limit quantity="fill_ratio" min="0.6"/>
    <limit quantity="lean_deg" max="20"/>
    <limit quantity="ground_below" min="0.5"/>
    <limit quantity="base_below_border_px" min="-8"/>
    <limit quantity="base_below_horizon_px" min="-60"/>
    <limit quantity="top_above_horizon_px" min="-60"/>
    <limit quantity="size_ratio" min="0.3" max="3"/>
    <limit quantity="aspect_share" min="0.5"/>
  </landmark>

  <landmark name="ball" kind="ball" classes="line black" size_mm="100">
    <limit quantity="area_px" min="12"/>
    <limit quantity="aspect" min="0.6" max="1.6"/>
    <limit quantity="fill_ratio" min="0.55" max="0.95"/>
    <limit quantity="field_around" min="0.5"/>
    <limit quantity="below_border_px" min="0"/>
    <limit quantity="below_horizon_px" min="-60"/>
    <limit quantity="size_ratio" min="0.4" max="2.5"/>
  </landmark>

  <landmark name="l-corner" kind="l-corner" classes="line">
    <limit quantity="angle_deg" min="10" max="170"/>
    <limit quantity="arm_px" min="12"/>
    <limit quantity="arm_bend_px" max="4.5"/>
    <limit quantity="room_px" min="40"/>
    <limit quantity="field_around" min="0.8"/>
    <limit quantity="behind_field" min="0.4"/>
    <limit quantity="below_border_px" min="5"/>
    <limit quantity="below_horizon_px" min="-40"/>
    <limit quantity="ground_angle_deg" min="25" max="155"/>
    <limit quantity="arm_mm" min="150"/>
  </landmark>
</hmanager-landmark-profiles>
