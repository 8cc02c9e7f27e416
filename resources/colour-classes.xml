<?xml version="1.0" encoding="UTF-8"?>
<!--
  Colour classes of the YUV lookup table (format: docs/colour.md). The order gives each class its
  id in a table; "unknown" must come first (id 0, the value of every cell nobody assigned).
  display is the colour the class is drawn in on a segmentation overlay (#rrggbb).
-->
<hmanager-colour-classes version="1">
  <class name="unknown"   display="#000000"/>
  <class name="field"     display="#00a000"/>
  <class name="line"      display="#ffffff"/>
  <class name="goal"      display="#ffe000"/>
  <class name="ball"      display="#ff6000"/>
  <class name="team-red"  display="#e00000"/>
  <class name="team-blue" display="#0040ff"/>
  <class name="black"     display="#404040"/>
</hmanager-colour-classes>
