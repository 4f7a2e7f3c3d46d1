<?xml version="1.0" encoding="UTF-8" ?>
<!-- Sixteen instances of the full Stanford dragon (16 × 871,414 = 13.9M triangles), one
     mesh in memory: every <surface type="Mesh"> naming the same file shares it. Run
     scripts/fetch-assets first. -->
<scene>
  <camera type="PerspectiveCamera">
    <viewPoint>0.55 0.65 0.95</viewPoint>
    <viewDir>-0.55 -0.58 -0.95</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>1.4</projDistance>
    <viewWidth>1.0</viewWidth>
    <viewHeight>1.0</viewHeight>
  </camera>
  <image>1024 1024</image>
  <backColor>0.08 0.09 0.12</backColor>
  <shader name="jade" type="Phong">
    <diffuseColor>0.25 0.6 0.35</diffuseColor><specularColor>0.4 0.4 0.4</specularColor><exponent>60</exponent>
  </shader>
  <shader name="ivory" type="Phong">
    <diffuseColor>0.7 0.65 0.55</diffuseColor><specularColor>0.4 0.4 0.4</specularColor><exponent>60</exponent>
  </shader>
  <shader name="floor" type="Lambertian"><diffuseColor>0.6 0.6 0.6</diffuseColor></shader>
  <surface type="Box"><shader ref="floor"/><minPt>-2 0.0 -2</minPt><maxPt>2 0.0527 2</maxPt></surface>
  <surface type="Group">
    <rotate>0 0 0</rotate>
    <translate>-0.375 0 -0.375</translate>
    <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 23 0</rotate>
    <translate>-0.375 0 -0.125</translate>
    <surface type="Mesh"><shader ref="ivory"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 46 0</rotate>
    <translate>-0.375 0 0.125</translate>
    <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 69 0</rotate>
    <translate>-0.375 0 0.375</translate>
    <surface type="Mesh"><shader ref="ivory"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 92 0</rotate>
    <translate>-0.125 0 -0.375</translate>
    <surface type="Mesh"><shader ref="ivory"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 115 0</rotate>
    <translate>-0.125 0 -0.125</translate>
    <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 138 0</rotate>
    <translate>-0.125 0 0.125</translate>
    <surface type="Mesh"><shader ref="ivory"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 161 0</rotate>
    <translate>-0.125 0 0.375</translate>
    <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 184 0</rotate>
    <translate>0.125 0 -0.375</translate>
    <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 207 0</rotate>
    <translate>0.125 0 -0.125</translate>
    <surface type="Mesh"><shader ref="ivory"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 230 0</rotate>
    <translate>0.125 0 0.125</translate>
    <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 253 0</rotate>
    <translate>0.125 0 0.375</translate>
    <surface type="Mesh"><shader ref="ivory"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 276 0</rotate>
    <translate>0.375 0 -0.375</translate>
    <surface type="Mesh"><shader ref="ivory"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 299 0</rotate>
    <translate>0.375 0 -0.125</translate>
    <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 322 0</rotate>
    <translate>0.375 0 0.125</translate>
    <surface type="Mesh"><shader ref="ivory"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <surface type="Group">
    <rotate>0 345 0</rotate>
    <translate>0.375 0 0.375</translate>
    <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  </surface>
  <light type="PointLight"><position>1.5 3 2</position><intensity>12 11.5 11</intensity></light>
  <light type="PointLight"><position>-2 1.2 1</position><intensity>2 2 2.6</intensity></light>
</scene>
