<?xml version="1.0" encoding="UTF-8" ?>
<!-- Texture filtering (ray2 extension): the same 8×8 texture on two spheres, nearest
     lookup on the left (the format's default), <filter>bilinear</filter> on the right. -->
<scene>
  <samples>4</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>0 0 6</viewPoint>
    <viewDir>0 0 -1</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>1.6</viewWidth>
    <viewHeight>0.8</viewHeight>
  </camera>
  <image>800 400</image>
  <backColor>0.1 0.1 0.12</backColor>
  <light type="PointLight"><position>2 4 8</position><intensity>70 70 70</intensity></light>
  <shader name="nearest" type="Lambertian">
    <texture type="RepeatTexture"><image>data/tiles.png</image></texture>
  </shader>
  <shader name="bilinear" type="Lambertian">
    <texture type="RepeatTexture"><image>data/tiles.png</image><filter>bilinear</filter></texture>
  </shader>
  <surface type="Group">
    <rotate>10 30 0</rotate><translate>-1.2 0 0</translate>
    <surface type="Sphere"><shader ref="nearest"/><radius>1</radius></surface>
  </surface>
  <surface type="Group">
    <rotate>10 30 0</rotate><translate>1.2 0 0</translate>
    <surface type="Sphere"><shader ref="bilinear"/><radius>1</radius></surface>
  </surface>
</scene>
