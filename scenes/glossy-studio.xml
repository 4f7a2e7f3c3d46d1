<?xml version="1.0" encoding="UTF-8" ?>
<!-- Glossy reflections of an HDR environment (ray2 extension): rough gold, silver and
     copper (Beckmann roughness 0.08, 0.2, 0.35) in the "colorful studio" map, whose lamps
     are thousands of times brighter than its mean, and no other light. The environment is
     importance-sampled by its brightness and combined with BRDF sampling by multiple
     importance sampling: clean at 16 samples per pixel. Run scripts/fetch-assets first. -->
<scene>
  <samples>16</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>0 0.6 7</viewPoint>
    <viewDir>0 -0.08 -1</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>1.6</viewWidth>
    <viewHeight>0.9</viewHeight>
  </camera>
  <image>400 225</image>
  <cubemap><filename>assets/colorful_studio_2k.hdr</filename></cubemap>
  <shader name="gold" type="Metal">
    <eta>0.18299 0.42108 1.3734</eta><k>3.4242 2.3459 1.7704</k><roughness>0.08</roughness>
  </shader>
  <shader name="silver" type="Metal">
    <eta>0.15943 0.14512 0.13547</eta><k>3.9291 3.19 2.3808</k><roughness>0.2</roughness>
  </shader>
  <shader name="copper" type="Metal">
    <eta>0.27105 0.67693 1.3164</eta><k>3.6092 2.6248 2.2921</k><roughness>0.35</roughness>
  </shader>
  <surface type="Sphere"><shader ref="gold"/><center>-2.2 0 0</center><radius>1</radius></surface>
  <surface type="Sphere"><shader ref="silver"/><center>0 0 0</center><radius>1</radius></surface>
  <surface type="Sphere"><shader ref="copper"/><center>2.2 0 0</center><radius>1</radius></surface>
</scene>
