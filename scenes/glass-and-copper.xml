<?xml version="1.0" encoding="UTF-8" ?>
<!-- ray2 demo (Ray 2 features): a glass ball, a Cook-Torrance copper ball, a glazed ball
     and a cylinder on a textured floor, under a procedural sky cubemap. The assets in
     data/ come from scripts/make-demo-assets.py. -->
<scene>
  <samples>4</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>0 2.2 11</viewPoint>
    <viewDir>0 -0.17 -1</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>1.6</viewWidth>
    <viewHeight>0.9</viewHeight>
  </camera>
  <image>960 540</image>
  <cubemap><filename>data/sky.pfm</filename><scaleFactor>1</scaleFactor></cubemap>

  <texture name="checks" type="RepeatTexture"><image>data/checker.png</image></texture>
  <shader name="floor" type="Lambertian"><texture ref="checks"/></shader>
  <shader name="glass" type="Glass"><refractiveIndex>1.5</refractiveIndex></shader>
  <shader name="copper" type="CookTorrance">
    <diffuseColor>0.35 0.12 0.06</diffuseColor>
    <specularColor>0.95 0.64 0.54</specularColor>
    <roughness>0.25</roughness>
    <refractiveIndex>1.2</refractiveIndex>
  </shader>
  <shader name="glazed" type="Glazed">
    <refractiveIndex>1.6</refractiveIndex>
    <substrate type="Phong">
      <diffuseColor>0.05 0.25 0.6</diffuseColor><specularColor>0.3 0.3 0.3</specularColor>
      <exponent>40</exponent>
    </substrate>
  </shader>
  <shader name="ivory" type="Phong">
    <diffuseColor>0.8 0.75 0.6</diffuseColor><specularColor>0.5 0.5 0.5</specularColor>
    <exponent>60</exponent>
  </shader>

  <surface type="Mesh"><shader ref="floor"/><data>data/floor.obj</data></surface>
  <surface type="Sphere"><shader ref="glass"/><center>0 0 0.8</center><radius>1</radius></surface>
  <surface type="Sphere"><shader ref="copper"/><center>-2.3 0 -1</center><radius>1</radius></surface>
  <surface type="Sphere"><shader ref="glazed"/><center>2.4 -0.2 -0.8</center><radius>0.8</radius></surface>
  <surface type="Group">
    <rotate>90 0 0</rotate>
    <translate>1.2 -0.2 -4</translate>
    <surface type="Cylinder"><shader ref="ivory"/><radius>0.6</radius><height>1.6</height></surface>
  </surface>

  <light type="PointLight"><position>5 7 6</position><intensity>60 58 52</intensity></light>
  <light type="DirectionalLight"><direction>0.45 0.55 -0.7</direction><intensity>0.9 0.85 0.75</intensity></light>
</scene>
