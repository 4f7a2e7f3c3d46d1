<?xml version="1.0" encoding="UTF-8" ?>
<!-- The full Stanford dragon, a glazed Cook-Torrance coat, on a Glazed floor in the
     "colorful studio" HDR environment (equirectangular .hdr, CC0), lit by a point light.
     Run scripts/fetch-assets first. -->
<scene>
  <samples>4</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>-0.08 0.19 0.36</viewPoint>
    <viewDir>0.08 -0.08 -0.36</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>1.5</projDistance>
    <viewWidth>1.0</viewWidth>
    <viewHeight>0.75</viewHeight>
  </camera>
  <image>800 600</image>
  <cubemap><filename>assets/colorful_studio_2k.hdr</filename><scaleFactor>0.6</scaleFactor></cubemap>
  <shader name="jade" type="Glazed">
    <refractiveIndex>1.6</refractiveIndex>
    <substrate type="CookTorrance">
      <diffuseColor>0.15 0.45 0.3</diffuseColor><specularColor>0.6 0.6 0.6</specularColor>
      <roughness>0.3</roughness><refractiveIndex>1.6</refractiveIndex>
    </substrate>
  </shader>
  <shader name="floor" type="Glazed">
    <refractiveIndex>1.5</refractiveIndex>
    <substrate type="Lambertian"><diffuseColor>0.25 0.22 0.2</diffuseColor></substrate>
  </shader>
  <surface type="Mesh"><shader ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  <surface type="Box"><shader ref="floor"/><minPt>-1 0.0 -1</minPt><maxPt>1 0.0527 1</maxPt></surface>
  <light type="PointLight"><position>0.5 1 0.8</position><intensity>1.6 1.5 1.4</intensity></light>
</scene>
