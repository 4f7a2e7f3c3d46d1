<?xml version="1.0" encoding="UTF-8" ?>
<!-- The full Stanford dragon, a glossy jade microfacet BSDF, on a diffuse floor in the
     "colorful studio" HDR environment (equirectangular .hdr, CC0), path traced: the 2018
     model with ray2's PathTracer integrator, so the floor lights the dragon's underside
     and the dragon tints the floor. Run scripts/fetch-assets first. -->
<scene>
  <samples>16</samples>
  <integrator type="PathTracer"/>
  <camera type="PerspectiveCamera">
    <viewPoint>-0.08 0.19 0.36</viewPoint>
    <viewDir>0.08 -0.08 -0.36</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>1.5</projDistance>
    <viewWidth>1.0</viewWidth>
    <viewHeight>0.75</viewHeight>
  </camera>
  <image>800 600</image>
  <environment type="Cubemap"><filename>assets/colorful_studio_2k.hdr</filename><scaleFactor>0.6</scaleFactor></environment>
  <bsdf name="jade" type="MicrofacetBSDF">
    <diffuseColor>0.15 0.45 0.3</diffuseColor><specularColor>0.6 0.6 0.6</specularColor>
    <roughness>0.3</roughness><refractiveIndex>1.6</refractiveIndex><disttype>1</disttype>
  </bsdf>
  <bsdf name="floor" type="LambertianBSDF"><diffuseColor>0.6 0.55 0.5</diffuseColor></bsdf>
  <surface type="Mesh"><bsdf ref="jade"/><data>assets/dragon_vrip.ply.gz</data></surface>
  <surface type="Box"><bsdf ref="floor"/><minPt>-1 0.0 -1</minPt><maxPt>1 0.0527 1</maxPt></surface>
</scene>
