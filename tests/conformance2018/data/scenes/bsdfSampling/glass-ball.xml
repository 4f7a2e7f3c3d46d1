<?xml version="1.0" encoding="UTF-8" ?>
<!--  A blue box sitting on a floor.
 -->
<scene>
  <camera type="PerspectiveCamera">
    <viewPoint>0 25 0</viewPoint>
    <viewDir>0 -1 0</viewDir>
    <viewUp>0 0 1</viewUp>
    <projDistance>20</projDistance>
    <viewWidth>4.8</viewWidth>
    <viewHeight>2.7</viewHeight>
  </camera>
  <image>
    480 270
  </image>
  <samples>4</samples>
  
  <integrator type="BSDFSamplingIntegrator" />
  
  <bsdf name="blue" type="LambertianBSDF">
    <diffuseColor>.2 .3 1</diffuseColor>
  </bsdf>
  <bsdf name="red" type="LambertianBSDF">
    <diffuseColor>1 .3 .2</diffuseColor>
  </bsdf>
  <bsdf name="gray" type="LambertianBSDF">
    <diffuseColor>.5 .5 .5</diffuseColor>
  </bsdf>
  <bsdf name="glass" type="GlassBSDF">
    <refractiveIndex>1.5</refractiveIndex>
  </bsdf>
  <surface type="Sphere">
    <bsdf ref="glass" />
    <center>0 5 0</center>
    <radius>1</radius>
  </surface>
  <surface type="Box">
    <bsdf ref="gray" />
    <minPt>-6 -1.1 -6</minPt>
    <maxPt>6 -1 6</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>-5.05 -1 -6</minPt>
    <maxPt>-4.95 -0.99 6</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>-3.05 -1 -6</minPt>
    <maxPt>-2.95 -0.99 6</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>-1.05 -1 -6</minPt>
    <maxPt>-0.95 -0.99 6</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>0.95 -1 -6</minPt>
    <maxPt>1.05 -0.99 6</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>2.95 -1 -6</minPt>
    <maxPt>3.05 -0.99 6</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>4.95 -1 -6</minPt>
    <maxPt>5.05 -0.99 6</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>-6 -1 -5.05</minPt>
    <maxPt>6 -0.99 -4.95</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>-6 -1 -3.05</minPt>
    <maxPt>6 -0.99 -2.95</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>-6 -1 -1.05</minPt>
    <maxPt>6 -0.99 -0.95</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>-6 -1 0.95</minPt>
    <maxPt>6 -0.99 1.05</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>-6 -1 2.95</minPt>
    <maxPt>6 -0.99 3.05</maxPt>
  </surface>
  <surface type="Box">
    <bsdf ref="blue" />
    <minPt>-6 -1 4.95</minPt>
    <maxPt>6 -0.99 5.05</maxPt>
  </surface>
  <light type="PointLight">
    <position>4 5 -3</position>
    <intensity>50 50 50</intensity>
  </light>
  <light type="PointLight">
    <position>-4 3 5</position>
    <intensity>40 40 40</intensity>
  </light>
</scene>
