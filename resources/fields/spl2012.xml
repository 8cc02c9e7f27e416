<?xml version="1.0" encoding="UTF-8"?>
<!--
  SPL 2012 field (the paper's field). Format: docs/fields.md.
  Field frame: origin at the centre spot, x towards the opponent goal, y to the left, z up; mm.
  Every coordinate is on the centre line of the 50 mm paint; the rule book's outer dimensions
  (6000 x 4000, penalty area 600 x 2200, ...) are taken to line centres.
-->
<hmanager-field version="1" name="spl2012"
                length_mm="6000" width_mm="4000" line_width_mm="50" border_mm="700">
  <!-- Outer lines -->
  <line name="own-goal-line"      x1="-3000" y1="-2000" x2="-3000" y2="2000"/>
  <line name="opponent-goal-line" x1="3000"  y1="-2000" x2="3000"  y2="2000"/>
  <line name="left-touch-line"    x1="-3000" y1="2000"  x2="3000"  y2="2000"/>
  <line name="right-touch-line"   x1="-3000" y1="-2000" x2="3000"  y2="-2000"/>
  <line name="centre-line"        x1="0"     y1="-2000" x2="0"     y2="2000"/>

  <!-- Penalty areas: 600 deep, 2200 wide -->
  <line name="own-penalty-front"      x1="-2400" y1="-1100" x2="-2400" y2="1100"/>
  <line name="own-penalty-left"       x1="-3000" y1="1100"  x2="-2400" y2="1100"/>
  <line name="own-penalty-right"      x1="-3000" y1="-1100" x2="-2400" y2="-1100"/>
  <line name="opponent-penalty-front" x1="2400"  y1="-1100" x2="2400"  y2="1100"/>
  <line name="opponent-penalty-left"  x1="2400"  y1="1100"  x2="3000"  y2="1100"/>
  <line name="opponent-penalty-right" x1="2400"  y1="-1100" x2="3000"  y2="-1100"/>

  <!-- Centre circle: diameter 1200 -->
  <circle name="centre-circle" x="0" y="0" radius_mm="600"/>

  <!-- Penalty marks 1800 from the goal line; no centre mark in the 2012 rules -->
  <mark name="own-penalty-mark"      x="-1200" y="0" size_mm="100"/>
  <mark name="opponent-penalty-mark" x="1200"  y="0" size_mm="100"/>

  <!-- Goals: inner width 1400, posts 100 in diameter, so post centres at y = +-750 on the goal
       line. left/right as seen by a robot on the field facing that goal. -->
  <goal name="own-goal" left_x="-3000" left_y="-750" right_x="-3000" right_y="750"
        post_diameter_mm="100" height_mm="800" depth_mm="500" colour="yellow"/>
  <goal name="opponent-goal" left_x="3000" left_y="750" right_x="3000" right_y="-750"
        post_diameter_mm="100" height_mm="800" depth_mm="500" colour="yellow"/>
</hmanager-field>
