<?xml version="1.0" encoding="UTF-8" ?>
<!-- The full Stanford dragon (871,414 triangles, gzipped ASCII PLY), Phong over a floor,
     two shadowed point lights. Run scripts/fetch-assets first. -->
<scene>
  <camera type="PerspectiveCamera">
    <viewPoint>-0.05 0.2 0.33</viewPoint>
    <viewDir>0.04 -0.09 -0.33</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>1.5</projDistance>
    <viewWidth>0.9</viewWidth>
    <viewHeight>0.9</viewHeight>
  </camera>
  <image>128 128</image>
  <backColor>0.08 0.09 0.12</backColor>
  <shader name="jade" type="Phong">
    <diffuseColor>0.25 0.6 0.35</diffuseColor><specularColor>0.4 0.4 0.4</specularColor>
    <exponent>60</exponent>
  </shader>
  <shader name="floor" type="Lambertian"><diffuseColor>0.6 0.6 0.6</diffuseColor></shader>
  <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  <surface type="Box"><shader ref="floor"/><minPt>-1 0.0 -1</minPt><maxPt>1 0.0527 1</maxPt></surface>
  <light type="PointLight"><position>0.5 1 0.8</position><intensity>1.6 1.5 1.4</intensity></light>
  <light type="PointLight"><position>-0.6 0.4 0.3</position><intensity>0.3 0.3 0.4</intensity></light>
</scene>
