<?xml version="1.0" encoding="UTF-8" ?>
<!--  Overlapping geometry.
 -->
<scene>
  <exposure>70</exposure>
  <camera type="ParallelCamera">
    <viewPoint>30 30 30</viewPoint>
    <viewDir>-1 -1 -1</viewDir>
    <viewUp>0 0 1</viewUp>
    <viewWidth>11</viewWidth>
    <viewHeight>11</viewHeight>
  </camera>
  <image>
    256 256
  </image>

<!--   <integrator type="PointLightIntegrator" /> -->

  <bsdf name="gray" type="MicrofacetBSDF">
    <diffuseColor>0.5 0.5 0.5</diffuseColor>
    <specularColor>1 1 1</specularColor>
  </bsdf>
  <bsdf name="glazed" type="GlazedBSDF">
    <refractiveIndex>1.5</refractiveIndex>
    <substrate type="LambertianBSDF">
      <diffuseColor>0.5 0.5 0.5</diffuseColor>
    </substrate>
  </bsdf>

  <surface type="Sphere">
    <bsdf ref="glazed" />
    <center>0 0 -30</center>
    <radius>30</radius>
  </surface>

  <surface type="Group">
    <translate>0 0 2.5</translate>
    <rotate>-45 0 0</rotate>
    <surface type="Cylinder">
      <bsdf ref="gray" />
      <center>0 0 0</center>
      <radius>1</radius>
      <height>5</height>
    </surface>
    <surface type="Group">
    <translate>0 0 2.5</translate>
    <surface type="Box">
      <bsdf ref="gray" />
      <minPt>-1 -1 -1</minPt>
      <maxPt>1 1 1</maxPt>
    </surface>
    <surface type="Group">
      <rotate>45 0 0</rotate>
      <surface type="Box">
        <bsdf ref="gray" />
        <minPt>-1 -1 -1</minPt>
        <maxPt>1 1 1</maxPt>
      </surface>
    </surface>
    <surface type="Group">
      <rotate>0 45 0</rotate>
      <surface type="Box">
        <bsdf ref="gray" />
        <minPt>-1 -1 -1</minPt>
        <maxPt>1 1 1</maxPt>
      </surface>
    </surface>
    <surface type="Group">
      <rotate>0 0 45</rotate>
      <surface type="Box">
        <bsdf ref="gray" />
        <minPt>-1 -1 -1</minPt>
        <maxPt>1 1 1</maxPt>
      </surface>
    </surface>
  </surface>
  </surface>

  <surface type="Group">
    <translate>0 0 2.5</translate>
    <rotate>0 45 0</rotate>
    <surface type="Cylinder">
      <bsdf ref="gray" />
      <center>0 0 0</center>
      <radius>1</radius>
      <height>5</height>
    </surface>
    <surface type="Group">
    <translate>0 0 2.5</translate>
    <surface type="Box">
      <bsdf ref="gray" />
      <minPt>-1 -1 -1</minPt>
      <maxPt>1 1 1</maxPt>
    </surface>
    <surface type="Group">
      <rotate>45 0 0</rotate>
      <surface type="Box">
        <bsdf ref="gray" />
        <minPt>-1 -1 -1</minPt>
        <maxPt>1 1 1</maxPt>
      </surface>
    </surface>
    <surface type="Group">
      <rotate>0 45 0</rotate>
      <surface type="Box">
        <bsdf ref="gray" />
        <minPt>-1 -1 -1</minPt>
        <maxPt>1 1 1</maxPt>
      </surface>
    </surface>
    <surface type="Group">
      <rotate>0 0 45</rotate>
      <surface type="Box">
        <bsdf ref="gray" />
        <minPt>-1 -1 -1</minPt>
        <maxPt>1 1 1</maxPt>
      </surface>
    </surface>
  </surface>
  </surface>

  <light type="PointLight">
    <position>100 100 100</position>
    <intensity>90 90 90</intensity>
  </light>

  <light type="PointLight">
    <position>100 0 0</position>
    <intensity>100 0 0</intensity>
  </light>

  <light type="PointLight">
    <position>0 100 0</position>
    <intensity>0 100 0</intensity>
  </light>

  <light type="PointLight">
    <position>0 0 100</position>
    <intensity>0 0 100</intensity>
  </light>
</scene>

