<?xml version="1.0" encoding="UTF-8" ?>
<!-- Metal (ray2 extension): gold, silver, copper and aluminium, each a conductor with its
     complex refractive index per R, G, B (fits to measured spectra); smooth in front,
     rough (glossy: one sampled microfacet reflection per eye sample) behind, in the
     "colorful studio" HDR environment (equirectangular .hdr, bilinear). Run
     scripts/fetch-assets first. -->
<scene>
  <samples>64</samples>
  <camera type="PerspectiveCamera">
    <viewPoint>0 3.2 10.5</viewPoint>
    <viewDir>0 -0.3 -1</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>1.6</viewWidth>
    <viewHeight>0.9</viewHeight>
  </camera>
  <image>800 450</image>
  <cubemap><filename>assets/colorful_studio_2k.hdr</filename><scaleFactor>0.8</scaleFactor></cubemap>
  <light type="PointLight"><position>4 8 6</position><intensity>90 90 90</intensity></light>
  <shader name="gold" type="Metal"><eta>0.18299 0.42108 1.3734</eta><k>3.4242 2.3459 1.7704</k></shader>
  <shader name="silver" type="Metal"><eta>0.15943 0.14512 0.13547</eta><k>3.9291 3.19 2.3808</k></shader>
  <shader name="copper" type="Metal"><eta>0.27105 0.67693 1.3164</eta><k>3.6092 2.6248 2.2921</k></shader>
  <shader name="aluminium" type="Metal"><eta>1.3456 0.96521 0.61722</eta><k>7.4746 6.3995 5.3031</k></shader>
  <shader name="rough-gold" type="Metal">
    <eta>0.18299 0.42108 1.3734</eta><k>3.4242 2.3459 1.7704</k><roughness>0.12</roughness>
  </shader>
  <shader name="rough-silver" type="Metal">
    <eta>0.15943 0.14512 0.13547</eta><k>3.9291 3.19 2.3808</k><roughness>0.12</roughness>
  </shader>
  <shader name="rough-copper" type="Metal">
    <eta>0.27105 0.67693 1.3164</eta><k>3.6092 2.6248 2.2921</k><roughness>0.12</roughness>
  </shader>
  <shader name="rough-aluminium" type="Metal">
    <eta>1.3456 0.96521 0.61722</eta><k>7.4746 6.3995 5.3031</k><roughness>0.12</roughness>
  </shader>
  <shader name="floor" type="Lambertian"><diffuseColor>0.35 0.35 0.38</diffuseColor></shader>
  <surface type="Box"><shader ref="floor"/><minPt>-8 -1.1 -8</minPt><maxPt>8 -1 8</maxPt></surface>
  <surface type="Sphere"><shader ref="gold"/><center>-3.3 -0.2 1</center><radius>0.8</radius></surface>
  <surface type="Sphere"><shader ref="silver"/><center>-1.1 -0.2 1</center><radius>0.8</radius></surface>
  <surface type="Sphere"><shader ref="copper"/><center>1.1 -0.2 1</center><radius>0.8</radius></surface>
  <surface type="Sphere"><shader ref="aluminium"/><center>3.3 -0.2 1</center><radius>0.8</radius></surface>
  <surface type="Sphere"><shader ref="rough-gold"/><center>-3.3 -0.2 -1.5</center><radius>0.8</radius></surface>
  <surface type="Sphere"><shader ref="rough-silver"/><center>-1.1 -0.2 -1.5</center><radius>0.8</radius></surface>
  <surface type="Sphere"><shader ref="rough-copper"/><center>1.1 -0.2 -1.5</center><radius>0.8</radius></surface>
  <surface type="Sphere"><shader ref="rough-aluminium"/><center>3.3 -0.2 -1.5</center><radius>0.8</radius></surface>
</scene>
