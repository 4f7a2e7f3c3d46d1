<?xml version="1.0" encoding="UTF-8" ?>
<!-- Spotlights (ray2 extension): three coloured SpotLights with the beam and falloff of
     the one known course scene (0.09 and 0.12 radians) and a wide white one
     (0.35 + 0.25), on a grey floor with three spheres. Inside the beam a spot is a point
     light; across the falloff its intensity drops by a C¹ smoothstep to 0. -->
<scene>
  <samples>4</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>0 4.5 9</viewPoint>
    <viewDir>0 -0.5 -1</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>1.6</viewWidth>
    <viewHeight>0.9</viewHeight>
  </camera>
  <image>800 450</image>
  <backColor>0.02 0.02 0.03</backColor>
  <light type="SpotLight">
    <position>-3 6 2</position><direction>0.8 -6.3 -3</direction><intensity>60 12 10</intensity>
    <beamAngle>0.09</beamAngle><falloffAngle>0.12</falloffAngle>
  </light>
  <light type="SpotLight">
    <position>0 6 2</position><direction>0 -6.3 -3</direction><intensity>12 50 15</intensity>
    <beamAngle>0.09</beamAngle><falloffAngle>0.12</falloffAngle>
  </light>
  <light type="SpotLight">
    <position>3 6 2</position><direction>-0.8 -6.3 -3</direction><intensity>12 20 70</intensity>
    <beamAngle>0.09</beamAngle><falloffAngle>0.12</falloffAngle>
  </light>
  <light type="SpotLight">
    <position>0 7 -6</position><direction>0 -1 0.9</direction><intensity>14 14 14</intensity>
    <beamAngle>0.35</beamAngle><falloffAngle>0.25</falloffAngle>
  </light>
  <shader name="floor" type="Lambertian"><diffuseColor>0.7 0.7 0.7</diffuseColor></shader>
  <shader name="ivory" type="Phong">
    <diffuseColor>0.8 0.78 0.7</diffuseColor><specularColor>0.5 0.5 0.5</specularColor><exponent>80</exponent>
  </shader>
  <surface type="Box"><shader ref="floor"/><minPt>-30 -1.1 -30</minPt><maxPt>30 -1 10</maxPt></surface>
  <surface type="Sphere"><shader ref="ivory"/><center>-2.2 -0.3 -1</center><radius>0.7</radius></surface>
  <surface type="Sphere"><shader ref="ivory"/><center>0 -0.3 -1</center><radius>0.7</radius></surface>
  <surface type="Sphere"><shader ref="ivory"/><center>2.2 -0.3 -1</center><radius>0.7</radius></surface>
</scene>
