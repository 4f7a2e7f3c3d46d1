<?xml version="1.0" encoding="UTF-8" ?>
<!-- Depth of field (ray2 extension): a thin lens of diameter 0.4 focused 12.1 units ahead,
     on the third of five spheres receding along a checker floor. Lens points are
     stratified over the pixel's 8×8 samples. -->
<scene>
  <samples>64</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>0 1.5 8</viewPoint>
    <viewDir>0 -1.5 -12</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>2.0</viewWidth>
    <viewHeight>1.125</viewHeight>
    <aperture>0.4</aperture>
    <focusDistance>12.1</focusDistance>
  </camera>
  <image>800 450</image>
  <cubemap><filename>data/sky.pfm</filename></cubemap>
  <light type="PointLight"><position>6 10 8</position><intensity>150 145 140</intensity></light>
  <shader name="floor" type="Lambertian">
    <texture type="RepeatTexture"><image>data/checker.png</image></texture>
  </shader>
  <shader name="red" type="Phong">
    <diffuseColor>0.75 0.15 0.1</diffuseColor><specularColor>0.4 0.4 0.4</specularColor><exponent>60</exponent>
  </shader>
  <shader name="gold" type="Metal">
    <eta>0.18299 0.42108 1.3734</eta><k>3.4242 2.3459 1.7704</k>
  </shader>
  <surface type="Mesh"><shader ref="floor"/><data>data/floor.obj</data></surface>
  <surface type="Sphere"><shader ref="red"/><center>-2.4 0 2</center><radius>1</radius></surface>
  <surface type="Sphere"><shader ref="gold"/><center>-1.2 0 -1</center><radius>1</radius></surface>
  <surface type="Sphere"><shader ref="red"/><center>0 0 -4</center><radius>1</radius></surface>
  <surface type="Sphere"><shader ref="gold"/><center>1.2 0 -7</center><radius>1</radius></surface>
  <surface type="Sphere"><shader ref="red"/><center>2.4 0 -10</center><radius>1</radius></surface>
</scene>
