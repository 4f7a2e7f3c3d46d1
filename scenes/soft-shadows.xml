<?xml version="1.0" encoding="UTF-8" ?>
<!-- Soft shadows (ray2 extension): a 1.6×1.0 RectangleLight above a sphere, a box and a
     cylinder. One point on the light per eye sample, stratified over the pixel's 8×8
     samples, so the penumbrae converge as <samples> grows. -->
<scene>
  <samples>64</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>0 3.2 7.5</viewPoint>
    <viewDir>0 -0.45 -1</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>1.6</viewWidth>
    <viewHeight>0.9</viewHeight>
  </camera>
  <image>800 450</image>
  <backColor>0.05 0.05 0.07</backColor>
  <light type="RectangleLight">
    <position>0.5 3.5 0.5</position><normalDir>0 -1 0</normalDir><upDir>0 0 -1</upDir>
    <width>1.6</width><height>1.0</height><intensity>5 4.8 4.5</intensity>
  </light>
  <shader name="floor" type="Lambertian">
    <texture type="RepeatTexture"><image>data/checker.png</image></texture>
  </shader>
  <shader name="red" type="Phong">
    <diffuseColor>0.7 0.15 0.1</diffuseColor><specularColor>0.3 0.3 0.3</specularColor><exponent>40</exponent>
  </shader>
  <shader name="blue" type="Lambertian"><diffuseColor>0.15 0.3 0.7</diffuseColor></shader>
  <shader name="green" type="Lambertian"><diffuseColor>0.2 0.6 0.25</diffuseColor></shader>
  <surface type="Mesh"><shader ref="floor"/><data>data/floor.obj</data></surface>
  <surface type="Sphere"><shader ref="red"/><center>-1.8 0 0</center><radius>1</radius></surface>
  <surface type="Box"><shader ref="blue"/><minPt>-0.5 -1 -0.6</minPt><maxPt>0.6 0.4 0.5</maxPt></surface>
  <surface type="Group">
    <rotate>-90 0 0</rotate><translate>2 -1 0</translate>
    <surface type="Cylinder"><shader ref="green"/><center>0 0 0.9</center><radius>0.45</radius><height>1.8</height></surface>
  </surface>
</scene>
