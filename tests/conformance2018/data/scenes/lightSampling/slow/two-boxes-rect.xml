<?xml version="1.0" encoding="UTF-8" ?>
<!--
A box, sitting on a floor, illuminated by a single rectangular light.
It should produce a soft shadow behind the box.
You will need about 256 samples to get a nice smooth image, but you should
do your testing with 16 samples to save yourself time.
 -->
<scene>
  <samples>256</samples>
  <exposure>4</exposure>
  <camera type="PerspectiveCamera">
    <viewPoint>-4 3 8</viewPoint>
    <viewDir>4 -3 -8</viewDir>
    <viewUp>0 1 0</viewUp>
    <projDistance>1.2</projDistance>
    <viewWidth>0.5</viewWidth>
    <viewHeight>0.5</viewHeight>
  </camera>
  <image>
    450 450
  </image>
  <bsdf name="ground" type="LambertianBSDF">
    <diffuseColor>0.5 0.5 0.5</diffuseColor>
  </bsdf>
  <bsdf name="box" type="LambertianBSDF">
    <diffuseColor>0.2 0.2 0.2</diffuseColor>
  </bsdf>

  <surface type="Box">
    <minpt>-3 -2 -3</minpt>
    <maxpt>3 -0.7 3</maxpt>
    <bsdf ref="ground" />
  </surface>
  <surface type="Box">
    <minpt>-0.5 -0.7 -0.2</minpt>
    <maxpt>0.5 1.3 0.2</maxpt>
    <bsdf ref="ground" />
  </surface>
  
  <light type="RectangleLight">
    <position>3 10 5</position>
    <normalDir>0 -10 -5</normalDir>
    <upDir>0 1 0</upDir>
    <width>4</width>
    <height>4</height>
    <intensity>3 3 3</intensity>
  </light>

</scene>

