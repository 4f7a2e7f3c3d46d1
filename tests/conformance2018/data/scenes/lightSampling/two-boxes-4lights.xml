<?xml version="1.0" encoding="UTF-8" ?>
<!--
A scene for testing rectangular lights.
It consists of a box illuminated by four square lights in a horizontal plane above it.
If everything is correct, it will give exactly the same result as the same
scene illuminated by one large square light.  You can find that scene in the test
case "two-boxes-1light".
 -->
<scene>
  <samples>4</samples>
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
    <position>-1 5 -1</position>
    <normalDir>0 -1 0</normalDir>
    <upDir>0 0 1</upDir>
    <width>2</width>
    <height>2</height>
    <intensity>1 1 1</intensity>
  </light>
  <light type="RectangleLight">
    <position>1 5 -1</position>
    <normalDir>0 -1 0</normalDir>
    <upDir>0 0 1</upDir>
    <width>2</width>
    <height>2</height>
    <intensity>1 1 1</intensity>
  </light>
  <light type="RectangleLight">
    <position>-1 5 1</position>
    <normalDir>0 -1 0</normalDir>
    <upDir>0 0 1</upDir>
    <width>2</width>
    <height>2</height>
    <intensity>1 1 1</intensity>
  </light>
  <light type="RectangleLight">
    <position>1 5 1</position>
    <normalDir>0 -1 0</normalDir>
    <upDir>0 0 1</upDir>
    <width>2</width>
    <height>2</height>
    <intensity>1 1 1</intensity>
  </light>

</scene>

