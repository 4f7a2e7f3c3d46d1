<?xml version="1.0" encoding="UTF-8" ?>
<!-- The Cornell box (Embree's model: OBJ with relative indices and a material library,
     whose materials ray2 does not use) with a glass and a glazed sphere, lit by a point
     light under the ceiling. Run scripts/fetch-assets first. -->
<scene>
  <samples>4</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>278 273 -800</viewPoint>
    <viewDir>0 0 1</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>1</projDistance>
    <viewWidth>0.7</viewWidth>
    <viewHeight>0.7</viewHeight>
  </camera>
  <image>600 600</image>
  <shader name="walls" type="Lambertian"><diffuseColor>0.75 0.72 0.68</diffuseColor></shader>
  <shader name="glass" type="Glass"><refractiveIndex>1.5</refractiveIndex></shader>
  <shader name="red" type="Glazed">
    <refractiveIndex>1.5</refractiveIndex>
    <substrate type="Phong"><diffuseColor>0.7 0.08 0.05</diffuseColor><exponent>40</exponent></substrate>
  </shader>
  <surface type="Mesh"><shader ref="walls"/><data>assets/cornell_box.obj</data></surface>
  <surface type="Sphere"><shader ref="glass"/><center>190 250 150</center><radius>80</radius></surface>
  <surface type="Sphere"><shader ref="red"/><center>370 410 350</center><radius>80</radius></surface>
  <light type="PointLight"><position>278 500 280</position><intensity>90000 85000 80000</intensity></light>
</scene>
