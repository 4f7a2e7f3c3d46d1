<?xml version="1.0" encoding="UTF-8" ?>
<!-- ray2 demo: Phong and Lambertian spheres and boxes, a nested rotated group, hard
     shadows from two point lights and a directional light. -->
<scene>
  <exposure>1.4</exposure>
  <backColor>0.05 0.07 0.12</backColor>
  <samples>9</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>6 4.5 9</viewPoint>
    <viewDir>-6 -3.7 -9</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>1.6</viewWidth>
    <viewHeight>0.9</viewHeight>
  </camera>
  <image>960 540</image>

  <shader name="floor" type="Lambertian"><diffuseColor>0.55 0.55 0.5</diffuseColor></shader>
  <shader name="red" type="Phong">
    <diffuseColor>0.7 0.1 0.08</diffuseColor><specularColor>0.8 0.8 0.8</specularColor>
    <exponent>80</exponent>
  </shader>
  <shader name="gold" type="Phong">
    <diffuseColor>0.6 0.45 0.1</diffuseColor><specularColor>1 0.85 0.4</specularColor>
    <exponent>30</exponent>
  </shader>
  <shader name="teal" type="Lambertian"><diffuseColor>0.1 0.5 0.5</diffuseColor></shader>

  <surface type="Box">
    <shader ref="floor"/>
    <minPt>-8 -1.1 -8</minPt><maxPt>8 -1 8</maxPt>
  </surface>
  <surface type="Sphere"><shader ref="red"/><center>0 0 0</center><radius>1</radius></surface>
  <surface type="Sphere"><shader ref="gold"/><center>2.2 -0.4 1.2</center><radius>0.6</radius></surface>
  <surface type="Group">
    <rotate>0 35 0</rotate>
    <translate>-2.3 -0.3 0.8</translate>
    <surface type="Box"><shader ref="teal"/><minPt>-0.7 -0.7 -0.7</minPt><maxPt>0.7 0.7 0.7</maxPt></surface>
    <surface type="Group">
      <scale>0.5 0.5 0.5</scale>
      <translate>0 1.2 0</translate>
      <surface type="Sphere"><shader ref="gold"/></surface>
    </surface>
  </surface>

  <light type="PointLight"><position>4 8 6</position><intensity>40 38 34</intensity></light>
  <light type="PointLight"><position>-6 3 4</position><intensity>8 9 12</intensity></light>
  <light type="DirectionalLight"><direction>-1 2 -1</direction><intensity>0.15 0.15 0.2</intensity></light>
</scene>
