<?xml version="1.0" encoding="UTF-8" ?>
<!-- The Stanford bunny (69,666 triangles, OBJ with vertex normals) in glass beside a
     Cook-Torrance copy, under the sky cubemap. Run scripts/fetch-assets first. -->
<scene>
  <samples>4</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>0 1.2 5.5</viewPoint>
    <viewDir>0 -0.25 -1</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>1.6</viewWidth>
    <viewHeight>0.9</viewHeight>
  </camera>
  <image>960 540</image>
  <cubemap><filename>data/sky.pfm</filename></cubemap>
  <texture name="checks" type="RepeatTexture"><image>data/checker.png</image></texture>
  <shader name="floor" type="Lambertian"><texture ref="checks"/></shader>
  <shader name="glass" type="Glass"><refractiveIndex>1.5</refractiveIndex></shader>
  <shader name="gold" type="CookTorrance">
    <diffuseColor>0.45 0.3 0.05</diffuseColor><specularColor>1 0.8 0.4</specularColor>
    <roughness>0.3</roughness><refractiveIndex>1.4</refractiveIndex>
  </shader>
  <surface type="Mesh"><shader ref="floor"/><data>data/floor.obj</data></surface>
  <surface type="Group">
    <translate>-1.1 -0.01 0</translate>
    <surface type="Mesh"><shader ref="glass"/><data>assets/bunny.obj</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 -40 0</rotate>
    <translate>1.2 -0.01 -0.5</translate>
    <surface type="Mesh"><shader ref="gold"/><data>assets/bunny.obj</data></surface>
  </surface>
  <light type="PointLight"><position>4 6 5</position><intensity>50 48 44</intensity></light>
  <light type="DirectionalLight"><direction>0.45 0.55 -0.7</direction><intensity>0.8 0.75 0.7</intensity></light>
</scene>
