<?xml version="1.0" encoding="UTF-8" ?>
<!-- The Cornell box (Embree's model, every wall the same diffuse white) lit by a
     rectangle light under its ceiling, path traced: the 2018 model with ray2's
     PathTracer integrator (indirect light, MIS on every bounce, Russian roulette).
     scripts/mitsuba-check renders the same scene with Mitsuba 3 and compares.
     Run scripts/fetch-assets first. -->
<scene>
  <samples>8</samples>
  <integrator type="PathTracer"/>
  <camera type="PerspectiveCamera">
    <viewPoint>278 273 -800</viewPoint>
    <viewDir>0 0 1</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>1</projDistance>
    <viewWidth>0.7</viewWidth>
    <viewHeight>0.7</viewHeight>
  </camera>
  <image>256 256</image>
  <bsdf name="walls" type="LambertianBSDF"><diffuseColor>0.75 0.72 0.68</diffuseColor></bsdf>
  <surface type="Mesh"><bsdf ref="walls"/><data>assets/cornell_box.obj</data></surface>
  <light type="RectangleLight">
    <position>278 547.9 279.5</position><normalDir>0 -1 0</normalDir><upDir>0 0 1</upDir>
    <width>130</width><height>105</height><intensity>17 12 4</intensity>
  </light>
</scene>
