<mujoco model="spirob">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" solver="Newton" cone="elliptic" impratio="10" iterations="50" gravity="0 -9.81 0"/>
  <visual><global offwidth="960" offheight="720"/></visual>
  <default>
    <joint limited="true" solreflimit="0.004 1" solimplimit="0.99 0.999 0.001"/>
    <geom contype="1" conaffinity="2" condim="3" friction="0.7 0.005 0.0001" solref="0.01 1" rgba="0.85 0.55 0.25 1"/>
    <site size="0.002" rgba="0.2 0.2 0.9 1"/>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.85 0.82" rgb2="0.72 0.76 0.72" width="300" height="300" mark="edge" markrgb="0.3 0.3 0.3"/>
    <material name="grid" texture="grid" texrepeat="20 20" texuniform="false"/>
    <mesh name="unit0" vertex="-0.0458798007 -0.0075 0 -0.0458798007 0.0075 0 0.0458798007 -0.0075 0 0.0458798007 0.0075 0 -0.0420991222 -0.0075 0.0475285293 -0.0420991222 0.0075 0.0475285293 0.0420991222 -0.0075 0.0475285293 0.0420991222 0.0075 0.0475285293"/>
    <mesh name="unit1" vertex="-0.0420991222 -0.0075 0 -0.0420991222 0.0075 0 0.0420991222 -0.0075 0 0.0420991222 0.0075 0 -0.0386299867 -0.0075 0.043611989 -0.0386299867 0.0075 0.043611989 0.0386299867 -0.0075 0.043611989 0.0386299867 0.0075 0.043611989"/>
    <mesh name="unit2" vertex="-0.0386299867 -0.0075 0 -0.0386299867 0.0075 0 0.0386299867 -0.0075 0 0.0386299867 0.0075 0 -0.0354467218 -0.0075 0.0400181873 -0.0354467218 0.0075 0.0400181873 0.0354467218 -0.0075 0.0400181873 0.0354467218 0.0075 0.0400181873"/>
    <mesh name="unit3" vertex="-0.0354467218 -0.0075 0 -0.0354467218 0.0075 0 0.0354467218 -0.0075 0 0.0354467218 0.0075 0 -0.0325257706 -0.0075 0.0367205291 -0.0325257706 0.0075 0.0367205291 0.0325257706 -0.0075 0.0367205291 0.0325257706 0.0075 0.0367205291"/>
    <mesh name="unit4" vertex="-0.0325257706 -0.0075 0 -0.0325257706 0.0075 0 0.0325257706 -0.0075 0 0.0325257706 0.0075 0 -0.0298455175 -0.0075 0.0336946111 -0.0298455175 0.0075 0.0336946111 0.0298455175 -0.0075 0.0336946111 0.0298455175 0.0075 0.0336946111"/>
    <mesh name="unit5" vertex="-0.0298455175 -0.0075 0 -0.0298455175 0.0075 0 0.0298455175 -0.0075 0 0.0298455175 0.0075 0 -0.0273861279 -0.0075 0.0309180409 -0.0273861279 0.0075 0.0309180409 0.0273861279 -0.0075 0.0309180409 0.0273861279 0.0075 0.0309180409"/>
    <mesh name="unit6" vertex="-0.0273861279 -0.0075 0 -0.0273861279 0.0075 0 0.0273861279 -0.0075 0 0.0273861279 0.0075 0 -0.0251294018 -0.0075 0.0283702711 -0.0251294018 0.0075 0.0283702711 0.0251294018 -0.0075 0.0283702711 0.0251294018 0.0075 0.0283702711"/>
    <mesh name="unit7" vertex="-0.0251294018 -0.0075 0 -0.0251294018 0.0075 0 0.0251294018 -0.0075 0 0.0251294018 0.0075 0 -0.0230586389 -0.0075 0.0260324476 -0.0230586389 0.0075 0.0260324476 0.0230586389 -0.0075 0.0260324476 0.0230586389 0.0075 0.0260324476"/>
    <mesh name="unit8" vertex="-0.0230586389 -0.0075 0 -0.0230586389 0.0075 0 0.0230586389 -0.0075 0 0.0230586389 0.0075 0 -0.0211585151 -0.0075 0.0238872702 -0.0211585151 0.0075 0.0238872702 0.0211585151 -0.0075 0.0238872702 0.0211585151 0.0075 0.0238872702"/>
    <mesh name="unit9" vertex="-0.0211585151 -0.0075 0 -0.0211585151 0.0075 0 0.0211585151 -0.0075 0 0.0211585151 0.0075 0 -0.0194149691 -0.0075 0.0219188639 -0.0194149691 0.0075 0.0219188639 0.0194149691 -0.0075 0.0219188639 0.0194149691 0.0075 0.0219188639"/>
    <mesh name="unit10" vertex="-0.0194149691 -0.0075 0 -0.0194149691 0.0075 0 0.0194149691 -0.0075 0 0.0194149691 0.0075 0 -0.0178150983 -0.0075 0.0201126621 -0.0178150983 0.0075 0.0201126621 0.0178150983 -0.0075 0.0201126621 0.0178150983 0.0075 0.0201126621"/>
    <mesh name="unit11" vertex="-0.0178150983 -0.0075 0 -0.0178150983 0.0075 0 0.0178150983 -0.0075 0 0.0178150983 0.0075 0 -0.0163470632 -0.0075 0.0184552986 -0.0163470632 0.0075 0.0184552986 0.0163470632 -0.0075 0.0184552986 0.0163470632 0.0075 0.0184552986"/>
    <mesh name="unit12" vertex="-0.0163470632 -0.0075 0 -0.0163470632 0.0075 0 0.0163470632 -0.0075 0 0.0163470632 0.0075 0 -0.015 -0.0075 0.0169345084 -0.015 0.0075 0.0169345084 0.015 -0.0075 0.0169345084 0.015 0.0075 0.0169345084"/>
  </asset>
  <worldbody>
    <light pos="0 1.5 0.2" dir="0 -1 0" directional="true"/>
    <camera name="overhead" pos="0 1.3 0.17" xyaxes="1 0 0 0 0 -1" fovy="35"/>
    <geom name="table" type="plane" size="0.5 0.5 0.01" pos="0 -0.0075 0.17" zaxis="0 1 0" material="grid" contype="0" conaffinity="0"/>
    <body name="base" pos="0 0 0">
      <geom name="mount" type="box" size="0.0458798007 0.0075 0.01" pos="0 0 -0.012" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
      <site name="left-1_0" pos="-0.0412918206 0 -0.0131975946"/>
      <site name="right-1_0" pos="0.0412918206 0 -0.0131975946"/>
      <body name="unit0" pos="0 0 0">
        <joint name="joint0" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.404" damping="0.0210850818"/>
        <geom name="unit0" type="mesh" mesh="unit0" mass="0.075894385"/>
        <site name="left0_0" pos="-0.0412918206 0 0.0131975946"/>
        <site name="left0_1" pos="-0.0358274966 0 0.0360774291"/>
        <site name="right0_0" pos="0.0412918206 0 0.0131975946"/>
        <site name="right0_1" pos="0.0358274966 0 0.0360774291"/>
        <site name="sample0" pos="0 0 0.0194101604" rgba="0 0 0 0"/>
        <site name="sample1" pos="0 0 0.0388203209" rgba="0 0 0 0"/>
        <body name="unit1" pos="0 0 0.0475285293">
          <joint name="joint1" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.372663216" damping="0.0163064448"/>
          <geom name="unit1" type="mesh" mesh="unit1" mass="0.0639017398"/>
          <site name="left1_0" pos="-0.0358274966 0 0.0114511002"/>
          <site name="left1_1" pos="-0.0311392416 0 0.0336593379"/>
          <site name="right1_0" pos="0.0358274966 0 0.0114511002"/>
          <site name="right1_1" pos="0.0311392416 0 0.0336593379"/>
          <site name="sample2" pos="0 0 0.010701952" rgba="0 0 0 0"/>
          <site name="sample3" pos="0 0 0.0301121124" rgba="0 0 0 0"/>
          <body name="unit2" pos="0 0 0.043611989">
            <joint name="joint2" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.343908707" damping="0.0125067521"/>
            <geom name="unit2" type="mesh" mesh="unit2" mass="0.0538041431"/>
            <site name="left2_0" pos="-0.0311392416 0 0.00995265116"/>
            <site name="left2_1" pos="-0.0271116244 0 0.0313528337"/>
            <site name="right2_0" pos="0.0311392416 0 0.00995265116"/>
            <site name="right2_1" pos="0.0271116244 0 0.0313528337"/>
            <site name="sample4" pos="0 0 0.00591028382" rgba="0 0 0 0"/>
            <site name="sample5" pos="0 0 0.0253204443" rgba="0 0 0 0"/>
            <body name="unit3" pos="0 0 0.0400181873">
              <joint name="joint3" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.317523685" damping="0.00949507649"/>
              <geom name="unit3" type="mesh" mesh="unit3" mass="0.0453021439"/>
              <site name="left3_0" pos="-0.0271116244 0 0.00866535361"/>
              <site name="left3_1" pos="-0.0236468604 0 0.0291625752"/>
              <site name="right3_0" pos="0.0271116244 0 0.00866535361"/>
              <site name="right3_1" pos="0.0236468604 0 0.0291625752"/>
              <site name="sample6" pos="0 0 0.0047124174" rgba="0 0 0 0"/>
              <site name="sample7" pos="0 0 0.0241225778" rgba="0 0 0 0"/>
              <body name="unit4" pos="0 0 0.0367205291">
                <joint name="joint4" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.293312894" damping="0.00711748993"/>
                <geom name="unit4" type="mesh" mesh="unit4" mass="0.0381436099"/>
                <site name="left4_0" pos="-0.0236468604 0 0.0075579539"/>
                <site name="left4_1" pos="-0.0206620724 0 0.0270906482"/>
                <site name="right4_0" pos="0.0236468604 0 0.0075579539"/>
                <site name="right4_1" pos="0.0206620724 0 0.0270906482"/>
                <site name="sample8" pos="0 0 0.00681220914" rgba="0 0 0 0"/>
                <site name="sample9" pos="0 0 0.0262223696" rgba="0 0 0 0"/>
                <body name="unit5" pos="0 0 0.0336946111">
                  <joint name="joint5" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.271097168" damping="0.0052499484"/>
                  <geom name="unit5" type="mesh" mesh="unit5" mass="0.0321162499"/>
                  <site name="left5_0" pos="-0.0206620724 0 0.00660396297"/>
                  <site name="left5_1" pos="-0.0180869794 0 0.0251371231"/>
                  <site name="right5_0" pos="0.0206620724 0 0.00660396297"/>
                  <site name="right5_1" pos="0.0180869794 0 0.0251371231"/>
                  <site name="sample10" pos="0 0 0.0119379189" rgba="0 0 0 0"/>
                  <body name="unit6" pos="0 0 0.0309180409">
                    <joint name="joint6" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.250712107" damping="0.00379256432"/>
                    <geom name="unit6" type="mesh" mesh="unit6" mass="0.0270413186"/>
                    <site name="left6_0" pos="-0.0180869794 0 0.0057809178"/>
                    <site name="left6_1" pos="-0.0158619476 0 0.0233005127"/>
                    <site name="right6_0" pos="0.0180869794 0 0.0057809178"/>
                    <site name="right6_1" pos="0.0158619476 0 0.0233005127"/>
                    <site name="sample11" pos="0 0 0.000430038418" rgba="0 0 0 0"/>
                    <site name="sample12" pos="0 0 0.0198401988" rgba="0 0 0 0"/>
                    <body name="unit7" pos="0 0 0.0283702711">
                      <joint name="joint7" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.232006856" damping="0.00266500859"/>
                      <geom name="unit7" type="mesh" mesh="unit7" mass="0.0227683155"/>
                      <site name="left7_0" pos="-0.0158619476 0 0.0050697584"/>
                      <site name="left7_1" pos="-0.0139363459 0 0.0215781455"/>
                      <site name="right7_0" pos="0.0158619476 0 0.0050697584"/>
                      <site name="right7_1" pos="0.0139363459 0 0.0215781455"/>
                      <site name="sample13" pos="0 0 0.0108800882" rgba="0 0 0 0"/>
                      <body name="unit8" pos="0 0 0.0260324476">
                        <joint name="joint8" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.251203771" damping="0.00194944073"/>
                        <geom name="unit8" type="mesh" mesh="unit8" mass="0.0191705219"/>
                        <site name="left8_0" pos="-0.0139363459 0 0.0044543021"/>
                        <site name="left8_1" pos="-0.0122671575 0 0.0199664701"/>
                        <site name="right8_0" pos="0.0139363459 0 0.0044543021"/>
                        <site name="right8_1" pos="0.0122671575 0 0.0199664701"/>
                        <site name="sample14" pos="0 0 0.00425780103" rgba="0 0 0 0"/>
                        <site name="sample15" pos="0 0 0.0236679615" rgba="0 0 0 0"/>
                        <body name="unit9" pos="0 0 0.0238872702">
                          <joint name="joint9" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.268832116" damping="0.00134170139"/>
                          <geom name="unit9" type="mesh" mesh="unit9" mass="0.0161412429"/>
                          <site name="left9_0" pos="-0.0122671575 0 0.00392080003"/>
                          <site name="left9_1" pos="-0.010817809 0 0.0184613012"/>
                          <site name="right9_0" pos="0.0122671575 0 0.00392080003"/>
                          <site name="right9_1" pos="0.010817809 0 0.0184613012"/>
                          <site name="sample16" pos="0 0 0.0191908517" rgba="0 0 0 0"/>
                          <body name="unit10" pos="0 0 0.0219188639">
                            <joint name="joint10" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.285" damping="0.000844589872"/>
                            <geom name="unit10" type="mesh" mesh="unit10" mass="0.0135906432"/>
                            <site name="left10_0" pos="-0.010817809 0 0.00345756265"/>
                            <site name="left10_1" pos="-0.00955718096 0 0.0170580184"/>
                            <site name="right10_0" pos="0.010817809 0 0.00345756265"/>
                            <site name="right10_1" pos="0.00955718096 0 0.0170580184"/>
                            <site name="sample17" pos="0 0 0.0166821483" rgba="0 0 0 0"/>
                            <body name="unit11" pos="0 0 0.0201126621">
                              <joint name="joint11" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.285" damping="0.000447942813"/>
                              <geom name="unit11" type="mesh" mesh="unit11" mass="0.011443083"/>
                              <site name="left11_0" pos="-0.00955718096 0 0.0030546437"/>
                              <site name="left11_1" pos="-0.00845877341 0 0.0157517253"/>
                              <site name="right11_0" pos="0.00955718096 0 0.0030546437"/>
                              <site name="right11_1" pos="0.00845877341 0 0.0157517253"/>
                              <site name="sample18" pos="0 0 0.0159796466" rgba="0 0 0 0"/>
                              <body name="unit12" pos="0 0 0.0184552986">
                                <joint name="joint12" type="hinge" axis="0 -1 0" range="-0.513992385 0.513992385" stiffness="0.285" damping="0.00018150658"/>
                                <geom name="unit12" type="mesh" mesh="unit12" mass="0.00963487496"/>
                                <site name="left12_0" pos="-0.00845877341 0 0.00270357326"/>
                                <site name="left12_1" pos="-0.0075 0 0.0169345084"/>
                                <site name="right12_0" pos="0.00845877341 0 0.00270357326"/>
                                <site name="right12_1" pos="0.0075 0 0.0169345084"/>
                                <site name="sample19" pos="0 0 0.0169345084" rgba="0 0 0 0"/>
                                <site name="tip" pos="0 0 0.0169345084"/>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="spool_left" pos="-0.0412918206 0 -0.0231975946">
      <joint name="spool_left" type="slide" axis="0 0 -1" limited="false" actuatorfrcrange="-110 110"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <site name="spool_left" pos="0 0 0"/>
    </body>
    <body name="spool_right" pos="0.0412918206 0 -0.0231975946">
      <joint name="spool_right" type="slide" axis="0 0 -1" limited="false" actuatorfrcrange="-110 110"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <site name="spool_right" pos="0 0 0"/>
    </body>
    <body name="object" pos="0 0 0">
      <joint name="object_x" type="slide" axis="1 0 0" limited="false" frictionloss="0.05886" damping="0.01"/>
      <joint name="object_z" type="slide" axis="0 0 1" limited="false" frictionloss="0.05886" damping="0.01"/>
      <joint name="object_yaw" type="hinge" axis="0 1 0" limited="false" frictionloss="0.00044145"/>
      <geom name="object" type="cylinder" size="0.015 0.015" zaxis="0 1 0" mass="0.02" contype="2" conaffinity="3" rgba="0.2 0.6 0.9 1"/>
      <site name="object" pos="0 0 0"/>
    </body>
    <body name="obstacle" pos="5 0 0">
      <geom name="obstacle" type="cylinder" size="0.015 0.015" zaxis="0 1 0" contype="2" conaffinity="1" rgba="0.5 0.5 0.5 1"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="left" width="0.001" limited="true" range="0 0.57415723" solreflimit="0.004 1" solimplimit="0.99 0.999 0.001">
      <site site="spool_left"/>
      <site site="left-1_0"/>
      <site site="left0_0"/>
      <site site="left0_1"/>
      <site site="left1_0"/>
      <site site="left1_1"/>
      <site site="left2_0"/>
      <site site="left2_1"/>
      <site site="left3_0"/>
      <site site="left3_1"/>
      <site site="left4_0"/>
      <site site="left4_1"/>
      <site site="left5_0"/>
      <site site="left5_1"/>
      <site site="left6_0"/>
      <site site="left6_1"/>
      <site site="left7_0"/>
      <site site="left7_1"/>
      <site site="left8_0"/>
      <site site="left8_1"/>
      <site site="left9_0"/>
      <site site="left9_1"/>
      <site site="left10_0"/>
      <site site="left10_1"/>
      <site site="left11_0"/>
      <site site="left11_1"/>
      <site site="left12_0"/>
      <site site="left12_1"/>
    </spatial>
    <spatial name="right" width="0.001" limited="true" range="0 0.57415723" solreflimit="0.004 1" solimplimit="0.99 0.999 0.001">
      <site site="spool_right"/>
      <site site="right-1_0"/>
      <site site="right0_0"/>
      <site site="right0_1"/>
      <site site="right1_0"/>
      <site site="right1_1"/>
      <site site="right2_0"/>
      <site site="right2_1"/>
      <site site="right3_0"/>
      <site site="right3_1"/>
      <site site="right4_0"/>
      <site site="right4_1"/>
      <site site="right5_0"/>
      <site site="right5_1"/>
      <site site="right6_0"/>
      <site site="right6_1"/>
      <site site="right7_0"/>
      <site site="right7_1"/>
      <site site="right8_0"/>
      <site site="right8_1"/>
      <site site="right9_0"/>
      <site site="right9_1"/>
      <site site="right10_0"/>
      <site site="right10_1"/>
      <site site="right11_0"/>
      <site site="right11_1"/>
      <site site="right12_0"/>
      <site site="right12_1"/>
    </spatial>
  </tendon>
  <actuator>
    <general name="left" joint="spool_left" ctrlrange="0 1" ctrllimited="true" forcerange="-110 110" forcelimited="true" gaintype="fixed" gainprm="35200" biastype="affine" biasprm="0 -110000 0"/>
    <general name="right" joint="spool_right" ctrlrange="0 1" ctrllimited="true" forcerange="-110 110" forcelimited="true" gaintype="fixed" gainprm="35200" biastype="affine" biasprm="0 -110000 0"/>
    <general name="left_back_emf" joint="spool_left" ctrllimited="false" gaintype="fixed" gainprm="0" biastype="affine" biasprm="0 0 -1375"/>
    <general name="right_back_emf" joint="spool_right" ctrllimited="false" gaintype="fixed" gainprm="0" biastype="affine" biasprm="0 0 -1375"/>
  </actuator>
  <sensor>
    <framepos name="tip" objtype="site" objname="tip"/>
    <framepos name="sample0" objtype="site" objname="sample0"/>
    <framepos name="sample1" objtype="site" objname="sample1"/>
    <framepos name="sample2" objtype="site" objname="sample2"/>
    <framepos name="sample3" objtype="site" objname="sample3"/>
    <framepos name="sample4" objtype="site" objname="sample4"/>
    <framepos name="sample5" objtype="site" objname="sample5"/>
    <framepos name="sample6" objtype="site" objname="sample6"/>
    <framepos name="sample7" objtype="site" objname="sample7"/>
    <framepos name="sample8" objtype="site" objname="sample8"/>
    <framepos name="sample9" objtype="site" objname="sample9"/>
    <framepos name="sample10" objtype="site" objname="sample10"/>
    <framepos name="sample11" objtype="site" objname="sample11"/>
    <framepos name="sample12" objtype="site" objname="sample12"/>
    <framepos name="sample13" objtype="site" objname="sample13"/>
    <framepos name="sample14" objtype="site" objname="sample14"/>
    <framepos name="sample15" objtype="site" objname="sample15"/>
    <framepos name="sample16" objtype="site" objname="sample16"/>
    <framepos name="sample17" objtype="site" objname="sample17"/>
    <framepos name="sample18" objtype="site" objname="sample18"/>
    <framepos name="sample19" objtype="site" objname="sample19"/>
    <framepos name="object_pos" objtype="site" objname="object"/>
    <framelinvel name="object_vel" objtype="site" objname="object"/>
    <tendonlimitfrc name="tension_left" tendon="left"/>
    <tendonlimitfrc name="tension_right" tendon="right"/>
    <tendonpos name="path_left" tendon="left"/>
    <tendonpos name="path_right" tendon="right"/>
    <jointpos name="spool_left" joint="spool_left"/>
    <jointpos name="spool_right" joint="spool_right"/>
    <jointactuatorfrc name="motor_left" joint="spool_left"/>
    <jointactuatorfrc name="motor_right" joint="spool_right"/>
    <contact name="touch0" geom1="unit0" geom2="object" data="found" num="1"/>
    <contact name="touch1" geom1="unit1" geom2="object" data="found" num="1"/>
    <contact name="touch2" geom1="unit2" geom2="object" data="found" num="1"/>
    <contact name="touch3" geom1="unit3" geom2="object" data="found" num="1"/>
    <contact name="touch4" geom1="unit4" geom2="object" data="found" num="1"/>
    <contact name="touch5" geom1="unit5" geom2="object" data="found" num="1"/>
    <contact name="touch6" geom1="unit6" geom2="object" data="found" num="1"/>
    <contact name="touch7" geom1="unit7" geom2="object" data="found" num="1"/>
    <contact name="touch8" geom1="unit8" geom2="object" data="found" num="1"/>
    <contact name="touch9" geom1="unit9" geom2="object" data="found" num="1"/>
    <contact name="touch10" geom1="unit10" geom2="object" data="found" num="1"/>
    <contact name="touch11" geom1="unit11" geom2="object" data="found" num="1"/>
    <contact name="touch12" geom1="unit12" geom2="object" data="found" num="1"/>
  </sensor>
</mujoco>
