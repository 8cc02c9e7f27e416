<?xml version="1.0" encoding="UTF-8"?>
<!--
  SPL 2020+ field. Format: docs/fields.md.
  Field frame: origin at the centre spot, x towards the opponent goal, y to the left, z up; mm.
  Every coordinate is on the centre line of the 50 mm paint; the rule book's outer dimensions
  (9000 x 6000, penalty area 1650 x 4000, goal area 600 x 2200, ...) are taken to line centres.
-->
<hmanager-field version="1" name="spl2020"
                length_mm="9000" width_mm="6000" line_width_mm="50" border_mm="700">
  <!-- Outer lines -->
  <line name="own-goal-line"      x1="-4500" y1="-3000" x2="-4500" y2="3000"/>
  <line name="opponent-goal-line" x1="4500"  y1="-3000" x2="4500"  y2="3000"/>
  <line name="left-touch-line"    x1="-4500" y1="3000"  x2="4500"  y2="3000"/>
  <line name="right-touch-line"   x1="-4500" y1="-3000" x2="4500"  y2="-3000"/>
  <line name="centre-line"        x1="0"     y1="-3000" x2="0"     y2="3000"/>

  <!-- Penalty areas: 1650 deep, 4000 wide -->
  <line name="own-penalty-front"      x1="-2850" y1="-2000" x2="-2850" y2="2000"/>
  <line name="own-penalty-left"       x1="-4500" y1="2000"  x2="-2850" y2="2000"/>
  <line name="own-penalty-right"      x1="-4500" y1="-2000" x2="-2850" y2="-2000"/>
  <line name="opponent-penalty-front" x1="2850"  y1="-2000" x2="2850"  y2="2000"/>
  <line name="opponent-penalty-left"  x1="2850"  y1="2000"  x2="4500"  y2="2000"/>
  <line name="opponent-penalty-right" x1="2850"  y1="-2000" x2="4500"  y2="-2000"/>

  <!-- Goal areas: 600 deep, 2200 wide -->
  <line name="own-goal-area-front"      x1="-3900" y1="-1100" x2="-3900" y2="1100"/>
  <line name="own-goal-area-left"       x1="-4500" y1="1100"  x2="-3900" y2="1100"/>
  <line name="own-goal-area-right"      x1="-4500" y1="-1100" x2="-3900" y2="-1100"/>
  <line name="opponent-goal-area-front" x1="3900"  y1="-1100" x2="3900"  y2="1100"/>
  <line name="opponent-goal-area-left"  x1="3900"  y1="1100"  x2="4500"  y2="1100"/>
  <line name="opponent-goal-area-right" x1="3900"  y1="-1100" x2="4500"  y2="-1100"/>

  <!-- Centre circle: diameter 1500 -->
  <circle name="centre-circle" x="0" y="0" radius_mm="750"/>

  <!-- Penalty marks 1300 from the goal line, and the centre mark (a cross on the centre line) -->
  <mark name="own-penalty-mark"      x="-3200" y="0" size_mm="100"/>
  <mark name="opponent-penalty-mark" x="3200"  y="0" size_mm="100"/>
  <mark name="centre-mark"           x="0"     y="0" size_mm="100"/>

  <!-- Goals: inner width 1500, posts 100 in diameter, so post centres at y = +-800 on the goal
       line. left/right as seen by a robot on the field facing that goal. -->
  <goal name="own-goal" left_x="-4500" left_y="-800" right_x="-4500" right_y="800"
        post_diameter_mm="100" height_mm="800" depth_mm="500" colour="white"/>
  <goal name="opponent-goal" left_x="4500" left_y="800" right_x="4500" right_y="-800"
        post_diameter_mm="100" height_mm="800" depth_mm="500" colour="white"/>
</hmanager-field>
