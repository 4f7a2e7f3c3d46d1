<?xml version="1.0" encoding="UTF-8" ?>
<!--  Stanford Bunny mesh (500 triangles, with normals)
 -->
<scene>
  <samples>1</samples>
  <exposure>6.54321</exposure>
  <camera type="PerspectiveCamera">
    <viewPoint>4 6 8</viewPoint>
    <viewDir>-4 -6 -8</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>2</projDistance>
    <viewWidth>0.5</viewWidth>
    <viewHeight>0.5</viewHeight>
  </camera>
  <image>
    450 450
  </image>

   <integrator type="BSDFSamplingIntegrator" />

  <bsdf name="ground" type="LambertianBSDF">
    <diffuseColor>.05 1 0.2</diffuseColor>
  </bsdf>
  <bsdf name="bunny" type="MicrofacetBSDF">
    <diffuseColor>0.8 0.4 0.1</diffuseColor>
    <specularColor>0.9 0.7 0.3</specularColor>
  </bsdf>

  <surface type="Mesh">
    <bsdf ref="bunny" />
    <data>../meshes/bunnyNV.obj</data>
  </surface>
  <surface type="Box">
  	<minpt>-3 -2 -3</minpt>
  	<maxpt>3 -0.9 3</maxpt>
  	<bsdf ref="ground" />
  </surface>
  
  <light type="PointLight">
  	<position>3 10 5</position>
  	<intensity>9 9 9</intensity>
  </light>
</scene>

