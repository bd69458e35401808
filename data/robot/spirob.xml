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
    <mesh name="unit0" vertex="-0.042 -0.0075 0 -0.042 0.0075 0 0.042 -0.0075 0 0.042 0.0075 0 -0.038435953 -0.0075 0.0443097737 -0.038435953 0.0075 0.0443097737 0.038435953 -0.0075 0.0443097737 0.038435953 0.0075 0.0443097737"/>
    <mesh name="unit1" vertex="-0.038435953 -0.0075 0 -0.038435953 0.0075 0 0.038435953 -0.0075 0 0.038435953 0.0075 0 -0.0351743448 -0.0075 0.0405497233 -0.0351743448 0.0075 0.0405497233 0.0351743448 -0.0075 0.0405497233 0.0351743448 0.0075 0.0405497233"/>
    <mesh name="unit2" vertex="-0.0351743448 -0.0075 0 -0.0351743448 0.0075 0 0.0351743448 -0.0075 0 0.0351743448 0.0075 0 -0.032189511 -0.0075 0.0371087442 -0.032189511 0.0075 0.0371087442 0.032189511 -0.0075 0.0371087442 0.032189511 0.0075 0.0371087442"/>
    <mesh name="unit3" vertex="-0.032189511 -0.0075 0 -0.032189511 0.0075 0 0.032189511 -0.0075 0 0.032189511 0.0075 0 -0.0294579651 -0.0075 0.0339597607 -0.0294579651 0.0075 0.0339597607 0.0294579651 -0.0075 0.0339597607 0.0294579651 0.0075 0.0339597607"/>
    <mesh name="unit4" vertex="-0.0294579651 -0.0075 0 -0.0294579651 0.0075 0 0.0294579651 -0.0075 0 0.0294579651 0.0075 0 -0.0269582133 -0.0075 0.0310779944 -0.0269582133 0.0075 0.0310779944 0.0269582133 -0.0075 0.0310779944 0.0269582133 0.0075 0.0310779944"/>
    <mesh name="unit5" vertex="-0.0269582133 -0.0075 0 -0.0269582133 0.0075 0 0.0269582133 -0.0075 0 0.0269582133 0.0075 0 -0.0246705862 -0.0075 0.0284407698 -0.0246705862 0.0075 0.0284407698 0.0246705862 -0.0075 0.0284407698 0.0246705862 0.0075 0.0284407698"/>
    <mesh name="unit6" vertex="-0.0246705862 -0.0075 0 -0.0246705862 0.0075 0 0.0246705862 -0.0075 0 0.0246705862 0.0075 0 -0.0225770831 -0.0075 0.0260273355 -0.0225770831 0.0075 0.0260273355 0.0225770831 -0.0075 0.0260273355 0.0225770831 0.0075 0.0260273355"/>
    <mesh name="unit7" vertex="-0.0225770831 -0.0075 0 -0.0225770831 0.0075 0 0.0225770831 -0.0075 0 0.0225770831 0.0075 0 -0.0206612311 -0.0075 0.023818701 -0.0206612311 0.0075 0.023818701 0.0206612311 -0.0075 0.023818701 0.0206612311 0.0075 0.023818701"/>
    <mesh name="unit8" vertex="-0.0206612311 -0.0075 0 -0.0206612311 0.0075 0 0.0206612311 -0.0075 0 0.0206612311 0.0075 0 -0.0189079549 -0.0075 0.0217974875 -0.0189079549 0.0075 0.0217974875 0.0189079549 -0.0075 0.0217974875 0.0189079549 0.0075 0.0217974875"/>
    <mesh name="unit9" vertex="-0.0189079549 -0.0075 0 -0.0189079549 0.0075 0 0.0189079549 -0.0075 0 0.0189079549 0.0075 0 -0.0173034587 -0.0075 0.0199477906 -0.0173034587 0.0075 0.0199477906 0.0173034587 -0.0075 0.0199477906 0.0173034587 0.0075 0.0199477906"/>
    <mesh name="unit10" vertex="-0.0173034587 -0.0075 0 -0.0173034587 0.0075 0 0.0173034587 -0.0075 0 0.0173034587 0.0075 0 -0.0158351173 -0.0075 0.0182550557 -0.0158351173 0.0075 0.0182550557 0.0158351173 -0.0075 0.0182550557 0.0158351173 0.0075 0.0182550557"/>
    <mesh name="unit11" vertex="-0.0158351173 -0.0075 0 -0.0158351173 0.0075 0 0.0158351173 -0.0075 0 0.0158351173 0.0075 0 -0.0144913767 -0.0075 0.0167059634 -0.0144913767 0.0075 0.0167059634 0.0144913767 -0.0075 0.0167059634 0.0144913767 0.0075 0.0167059634"/>
    <mesh name="unit12" vertex="-0.0144913767 -0.0075 0 -0.0144913767 0.0075 0 0.0144913767 -0.0075 0 0.0144913767 0.0075 0 -0.0132616637 -0.0075 0.0152883244 -0.0132616637 0.0075 0.0152883244 0.0132616637 -0.0075 0.0152883244 0.0132616637 0.0075 0.0152883244"/>
    <mesh name="unit13" vertex="-0.0132616637 -0.0075 0 -0.0132616637 0.0075 0 0.0132616637 -0.0075 0 0.0132616637 0.0075 0 -0.012136302 -0.0075 0.0139909837 -0.012136302 0.0075 0.0139909837 0.012136302 -0.0075 0.0139909837 0.012136302 0.0075 0.0139909837"/>
    <mesh name="unit14" vertex="-0.012136302 -0.0075 0 -0.012136302 0.0075 0 0.012136302 -0.0075 0 0.012136302 0.0075 0 -0.0111064365 -0.0075 0.0128037332 -0.0111064365 0.0075 0.0128037332 0.0111064365 -0.0075 0.0128037332 0.0111064365 0.0075 0.0128037332"/>
    <mesh name="unit15" vertex="-0.0111064365 -0.0075 0 -0.0111064365 0.0075 0 0.0111064365 -0.0075 0 0.0111064365 0.0075 0 -0.0101639636 -0.0075 0.0117172306 -0.0101639636 0.0075 0.0117172306 0.0101639636 -0.0075 0.0117172306 0.0101639636 0.0075 0.0117172306"/>
    <mesh name="unit16" vertex="-0.0101639636 -0.0075 0 -0.0101639636 0.0075 0 0.0101639636 -0.0075 0 0.0101639636 0.0075 0 -0.00930146728 -0.0075 0.0107229268 -0.00930146728 0.0075 0.0107229268 0.00930146728 -0.0075 0.0107229268 0.00930146728 0.0075 0.0107229268"/>
    <mesh name="unit17" vertex="-0.00930146728 -0.0075 0 -0.00930146728 0.0075 0 0.00930146728 -0.0075 0 0.00930146728 0.0075 0 -0.00851216093 -0.0075 0.00981299787 -0.00851216093 0.0075 0.00981299787 0.00851216093 -0.0075 0.00981299787 0.00851216093 0.0075 0.00981299787"/>
    <mesh name="unit18" vertex="-0.00851216093 -0.0075 0 -0.00851216093 0.0075 0 0.00851216093 -0.0075 0 0.00851216093 0.0075 0 -0.00778983375 -0.0075 0.00898028392 -0.00778983375 0.0075 0.00898028392 0.00778983375 -0.0075 0.00898028392 0.00778983375 0.0075 0.00898028392"/>
    <mesh name="unit19" vertex="-0.00778983375 -0.0075 0 -0.00778983375 0.0075 0 0.00778983375 -0.0075 0 0.00778983375 0.0075 0 -0.00712880199 -0.0075 0.00821823263 -0.00712880199 0.0075 0.00821823263 0.00712880199 -0.0075 0.00821823263 0.00712880199 0.0075 0.00821823263"/>
    <mesh name="unit20" vertex="-0.00712880199 -0.0075 0 -0.00712880199 0.0075 0 0.00712880199 -0.0075 0 0.00712880199 0.0075 0 -0.00652386424 -0.0075 0.00752084769 -0.00652386424 0.0075 0.00752084769 0.00652386424 -0.0075 0.00752084769 0.00652386424 0.0075 0.00752084769"/>
    <mesh name="unit21" vertex="-0.00652386424 -0.0075 0 -0.00652386424 0.0075 0 0.00652386424 -0.0075 0 0.00652386424 0.0075 0 -0.00597026046 -0.0075 0.00688264163 -0.00597026046 0.0075 0.00688264163 0.00597026046 -0.0075 0.00688264163 0.00597026046 0.0075 0.00688264163"/>
    <mesh name="unit22" vertex="-0.00597026046 -0.0075 0 -0.00597026046 0.0075 0 0.00597026046 -0.0075 0 0.00597026046 0.0075 0 -0.00546363453 -0.0075 0.00629859262 -0.00546363453 0.0075 0.00629859262 0.00546363453 -0.0075 0.00629859262 0.00546363453 0.0075 0.00629859262"/>
    <mesh name="unit23" vertex="-0.00546363453 -0.0075 0 -0.00546363453 0.0075 0 0.00546363453 -0.0075 0 0.00546363453 0.0075 0 -0.005 -0.0075 0.00576410499 -0.005 0.0075 0.00576410499 0.005 -0.0075 0.00576410499 0.005 0.0075 0.00576410499"/>
  </asset>
  <worldbody>
    <light pos="0 1.5 0.2" dir="0 -1 0" directional="true"/>
    <camera name="overhead" pos="0 1.3 0.17" xyaxes="1 0 0 0 0 -1" fovy="35"/>
    <geom name="table" type="plane" size="0.5 0.5 0.01" pos="0 -0.0075 0.17" zaxis="0 1 0" material="grid" contype="0" conaffinity="0"/>
    <body name="base" pos="0 0 0">
      <geom name="mount" type="box" size="0.042 0.0075 0.01" pos="0 0 -0.012" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
      <site name="anchor_left" pos="-0.0354213747 0 -0.01"/>
      <site name="anchor_right" pos="0.0354213747 0 -0.01"/>
      <body name="unit0" pos="0 0 0">
        <joint name="joint0" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.5" damping="0.184584261" armature="0.000252"/>
        <geom name="unit0" type="mesh" mesh="unit0" mass="0.0641537797"/>
        <site name="left0" pos="-0.0354213747 0 0.0221548869"/>
        <site name="right0" pos="0.0354213747 0 0.0221548869"/>
        <site name="sample0" pos="0 0 0.023" rgba="0 0 0 0"/>
        <body name="unit1" pos="0 0 0.0443097737">
          <joint name="joint1" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.383208465" damping="0.134735697" armature="0.000230615718"/>
          <geom name="unit1" type="mesh" mesh="unit1" mass="0.0537277897"/>
          <site name="left1" pos="-0.0310576365 0 0.0202748617"/>
          <site name="right1" pos="0.0310576365 0 0.0202748617"/>
          <site name="sample1" pos="0 0 0.0016902263" rgba="0 0 0 0"/>
          <site name="sample2" pos="0 0 0.0246902263" rgba="0 0 0 0"/>
          <body name="unit2" pos="0 0 0.0405497233">
            <joint name="joint2" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.293697455" damping="0.0983055531" armature="0.000211046069"/>
            <geom name="unit2" type="mesh" mesh="unit2" mass="0.0449961858"/>
            <site name="left2" pos="-0.0272848843 0 0.0185543721"/>
            <site name="right2" pos="0.0272848843 0 0.0185543721"/>
            <site name="sample3" pos="0 0 0.00714050299" rgba="0 0 0 0"/>
            <site name="sample4" pos="0 0 0.030140503" rgba="0 0 0 0"/>
            <body name="unit3" pos="0 0 0.0371087442">
              <joint name="joint3" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.225094701" damping="0.0716970977" armature="0.000193137066"/>
              <geom name="unit3" type="mesh" mesh="unit3" mass="0.0376836036"/>
              <site name="left3" pos="-0.0240171029 0 0.0169798803"/>
              <site name="right3" pos="0.0240171029 0 0.0169798803"/>
              <site name="sample5" pos="0 0 0.0160317587" rgba="0 0 0 0"/>
              <body name="unit4" pos="0 0 0.0339597607">
                <joint name="joint4" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.17251639" damping="0.0522754406" armature="0.00017674779"/>
                <geom name="unit4" type="mesh" mesh="unit4" mass="0.0315594302"/>
                <site name="left4" pos="-0.0211814051 0 0.0155389972"/>
                <site name="right4" pos="0.0211814051 0 0.0155389972"/>
                <site name="sample6" pos="0 0 0.00507199804" rgba="0 0 0 0"/>
                <site name="sample7" pos="0 0 0.028071998" rgba="0 0 0 0"/>
                <body name="unit5" pos="0 0 0.0310779944">
                  <joint name="joint5" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.132219482" damping="0.0381106073" armature="0.00016174928"/>
                  <geom name="unit5" type="mesh" mesh="unit5" mass="0.0264305305"/>
                  <site name="left5" pos="-0.01871597 0 0.0142203849"/>
                  <site name="right5" pos="0.01871597 0 0.0142203849"/>
                  <site name="sample8" pos="0 0 0.0199940036" rgba="0 0 0 0"/>
                  <body name="unit6" pos="0 0 0.0284407698">
                    <joint name="joint6" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.101335249" damping="0.0277891933" armature="0.000148023517"/>
                    <geom name="unit6" type="mesh" mesh="unit6" mass="0.0221351569"/>
                    <site name="left6" pos="-0.0165683107 0 0.0130136678"/>
                    <site name="right6" pos="0.0165683107 0 0.0130136678"/>
                    <site name="sample9" pos="0 0 0.0145532338" rgba="0 0 0 0"/>
                    <body name="unit7" pos="0 0 0.0260273355">
                      <joint name="joint7" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.0776650505" damping="0.0202762948" armature="0.000135462499"/>
                      <geom name="unit7" type="mesh" mesh="unit7" mass="0.0185378486"/>
                      <site name="left7" pos="-0.0146938182 0 0.0119093505"/>
                      <site name="right7" pos="0.0146938182 0 0.0119093505"/>
                      <site name="sample10" pos="0 0 0.0115258983" rgba="0 0 0 0"/>
                      <body name="unit8" pos="0 0 0.023818701">
                        <joint name="joint8" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.0595238095" damping="0.0148142946" armature="0.000123967386"/>
                        <geom name="unit8" type="mesh" mesh="unit8" mass="0.015525159"/>
                        <site name="left8" pos="-0.013054536 0 0.0108987437"/>
                        <site name="right8" pos="0.013054536 0 0.0108987437"/>
                        <site name="sample11" pos="0 0 0.0107071972" rgba="0 0 0 0"/>
                        <body name="unit9" pos="0 0 0.0217974875">
                          <joint name="joint9" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.0456200553" damping="0.0108486634" armature="0.00011344773"/>
                          <geom name="unit9" type="mesh" mesh="unit9" mass="0.0130020785"/>
                          <site name="left9" pos="-0.01161813 0 0.00997389528"/>
                          <site name="right9" pos="0.01161813 0 0.00997389528"/>
                          <site name="sample12" pos="0 0 0.0119097098" rgba="0 0 0 0"/>
                          <body name="unit10" pos="0 0 0.0199477906">
                            <joint name="joint10" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.0349639827" damping="0.00797356817" armature="0.000103820752"/>
                            <geom name="unit10" type="mesh" mesh="unit10" mass="0.0108890379"/>
                            <site name="left10" pos="-0.0103570209 0 0.00912752786"/>
                            <site name="right10" pos="0.0103570209 0 0.00912752786"/>
                            <site name="sample13" pos="0 0 0.0149619192" rgba="0 0 0 0"/>
                            <body name="unit11" pos="0 0 0.0182550557">
                              <joint name="joint11" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.0267969883" damping="0.00589200239" armature="9.50107037e-05"/>
                              <geom name="unit11" type="mesh" mesh="unit11" mass="0.00911939939"/>
                              <site name="left11" pos="-0.00924765405 0 0.00835298171"/>
                              <site name="right11" pos="0.00924765405 0 0.00835298171"/>
                              <body name="unit12" pos="0 0 0.0167059634">
                                <joint name="joint12" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.0205376655" damping="0.00438657866" armature="8.69482605e-05"/>
                                <geom name="unit12" type="mesh" mesh="unit12" mass="0.00763735473"/>
                                <site name="left12" pos="-0.00826988403 0 0.00764416219"/>
                                <site name="right12" pos="0.00826988403 0 0.00764416219"/>
                                <site name="sample14" pos="0 0 0.00300090009" rgba="0 0 0 0"/>
                                <body name="unit13" pos="0 0 0.0152883244">
                                  <joint name="joint13" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.0157404145" damping="0.00329816182" armature="7.95699822e-05"/>
                                  <geom name="unit13" type="mesh" mesh="unit13" mass="0.00639616545"/>
                                  <site name="left13" pos="-0.00740645629 0 0.00699549187"/>
                                  <site name="right13" pos="0.00740645629 0 0.00699549187"/>
                                  <site name="sample15" pos="0 0 0.0107125757" rgba="0 0 0 0"/>
                                  <body name="unit14" pos="0 0 0.0139909837">
                                    <joint name="joint14" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.0120637201" damping="0.00251028574" armature="7.28178118e-05"/>
                                    <geom name="unit14" type="mesh" mesh="unit14" mass="0.00535668878"/>
                                    <site name="left14" pos="-0.00664256976 0 0.00640186659"/>
                                    <site name="right14" pos="0.00664256976 0 0.00640186659"/>
                                    <body name="unit15" pos="0 0 0.0128037332">
                                      <joint name="joint15" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.00924583935" damping="0.00193783924" armature="6.66386188e-05"/>
                                      <geom name="unit15" type="mesh" mesh="unit15" mass="0.00448614329"/>
                                      <site name="left15" pos="-0.00596550789 0 0.00585861532"/>
                                      <site name="right15" pos="0.00596550789 0 0.00585861532"/>
                                      <site name="sample16" pos="0 0 0.00691785878" rgba="0 0 0 0"/>
                                      <body name="unit16" pos="0 0 0.0117172306">
                                        <joint name="joint16" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.0070861678" damping="0.00151887976" armature="6.09837814e-05"/>
                                        <geom name="unit16" type="mesh" mesh="unit16" mass="0.00375707502"/>
                                        <site name="left16" pos="-0.00536432714 0 0.0053614634"/>
                                        <site name="right16" pos="0.00536432714 0 0.0053614634"/>
                                        <body name="unit17" pos="0 0 0.0107229268">
                                          <joint name="joint17" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.00543095897" damping="0.00120868683" armature="5.58088037e-05"/>
                                          <geom name="unit17" type="mesh" mesh="unit17" mass="0.00314649172"/>
                                          <site name="left17" pos="-0.00482959372 0 0.00490649893"/>
                                          <site name="right17" pos="0.00482959372 0 0.00490649893"/>
                                          <site name="sample17" pos="0 0 0.00747770134" rgba="0 0 0 0"/>
                                          <body name="unit18" pos="0 0 0.00981299787">
                                            <joint name="joint18" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.00416237889" damping="0.000975366242" armature="5.10729656e-05"/>
                                            <geom name="unit18" type="mesh" mesh="unit18" mass="0.00263513773"/>
                                            <site name="left18" pos="-0.00435316106 0 0.00449014196"/>
                                            <site name="right18" pos="0.00435316106 0 0.00449014196"/>
                                            <body name="unit19" pos="0 0 0.00898028392">
                                              <joint name="joint19" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.00319011765" damping="0.000796509608" armature="4.67390025e-05"/>
                                              <geom name="unit19" type="mesh" mesh="unit19" mass="0.00220688674"/>
                                              <site name="left19" pos="-0.00392798146 0 0.00410911632"/>
                                              <site name="right19" pos="0.00392798146 0 0.00410911632"/>
                                              <body name="unit20" pos="0 0 0.00821823263">
                                                <joint name="joint20" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.00244496017" damping="0.000656602226" armature="4.2772812e-05"/>
                                                <geom name="unit20" type="mesh" mesh="unit20" mass="0.00184823322"/>
                                                <site name="left20" pos="-0.00354794665 0 0.00376042385"/>
                                                <site name="right20" pos="0.00354794665 0 0.00376042385"/>
                                                <site name="sample18" pos="0 0 0.00346618693" rgba="0 0 0 0"/>
                                                <body name="unit21" pos="0 0 0.00752084769">
                                                  <joint name="joint21" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.00187385887" damping="0.000545015261" armature="3.91431855e-05"/>
                                                  <geom name="unit21" type="mesh" mesh="unit21" mass="0.00154786649"/>
                                                  <site name="left21" pos="-0.00320775254 0 0.00344132081"/>
                                                  <site name="right21" pos="0.00320775254 0 0.00344132081"/>
                                                  <body name="unit22" pos="0 0 0.00688264163">
                                                    <joint name="joint22" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.00143615716" damping="0.000454489825" armature="3.58215628e-05"/>
                                                    <geom name="unit22" type="mesh" mesh="unit22" mass="0.00129631404"/>
                                                    <site name="left22" pos="-0.00290278457 0 0.00314929631"/>
                                                    <site name="right22" pos="0.00290278457 0 0.00314929631"/>
                                                    <body name="unit23" pos="0 0 0.00629859262">
                                                      <joint name="joint23" type="hinge" axis="0 -1 0" range="-0.526752044 0.526752044" stiffness="0.00110069516" damping="0.000380036385" armature="3.27818072e-05"/>
                                                      <geom name="unit23" type="mesh" mesh="unit23" mass="0.00108564278"/>
                                                      <site name="left23" pos="-0.00262902026 0 0.0028820525"/>
                                                      <site name="right23" pos="0.00262902026 0 0.0028820525"/>
                                                      <site name="sample19" pos="0 0 0.00576410499" rgba="0 0 0 0"/>
                                                      <site name="tip" pos="0 0 0.00576410499"/>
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
    <spatial name="left" width="0.001">
      <site site="anchor_left"/>
      <site site="left0"/>
      <site site="left1"/>
      <site site="left2"/>
      <site site="left3"/>
      <site site="left4"/>
      <site site="left5"/>
      <site site="left6"/>
      <site site="left7"/>
      <site site="left8"/>
      <site site="left9"/>
      <site site="left10"/>
      <site site="left11"/>
      <site site="left12"/>
      <site site="left13"/>
      <site site="left14"/>
      <site site="left15"/>
      <site site="left16"/>
      <site site="left17"/>
      <site site="left18"/>
      <site site="left19"/>
      <site site="left20"/>
      <site site="left21"/>
      <site site="left22"/>
      <site site="left23"/>
    </spatial>
    <spatial name="right" width="0.001">
      <site site="anchor_right"/>
      <site site="right0"/>
      <site site="right1"/>
      <site site="right2"/>
      <site site="right3"/>
      <site site="right4"/>
      <site site="right5"/>
      <site site="right6"/>
      <site site="right7"/>
      <site site="right8"/>
      <site site="right9"/>
      <site site="right10"/>
      <site site="right11"/>
      <site site="right12"/>
      <site site="right13"/>
      <site site="right14"/>
      <site site="right15"/>
      <site site="right16"/>
      <site site="right17"/>
      <site site="right18"/>
      <site site="right19"/>
      <site site="right20"/>
      <site site="right21"/>
      <site site="right22"/>
      <site site="right23"/>
    </spatial>
  </tendon>
  <actuator>
    <general name="left" tendon="left" ctrlrange="0 1" ctrllimited="true" forcerange="-60 0" forcelimited="true" gaintype="fixed" gainprm="-800" biastype="affine" biasprm="1571.04645 -2500 -20"/>
    <general name="right" tendon="right" ctrlrange="0 1" ctrllimited="true" forcerange="-60 0" forcelimited="true" gaintype="fixed" gainprm="-800" biastype="affine" biasprm="1571.04645 -2500 -20"/>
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
    <actuatorfrc name="force_left" actuator="left"/>
    <actuatorfrc name="force_right" actuator="right"/>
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
    <contact name="touch13" geom1="unit13" geom2="object" data="found" num="1"/>
    <contact name="touch14" geom1="unit14" geom2="object" data="found" num="1"/>
    <contact name="touch15" geom1="unit15" geom2="object" data="found" num="1"/>
    <contact name="touch16" geom1="unit16" geom2="object" data="found" num="1"/>
    <contact name="touch17" geom1="unit17" geom2="object" data="found" num="1"/>
    <contact name="touch18" geom1="unit18" geom2="object" data="found" num="1"/>
    <contact name="touch19" geom1="unit19" geom2="object" data="found" num="1"/>
    <contact name="touch20" geom1="unit20" geom2="object" data="found" num="1"/>
    <contact name="touch21" geom1="unit21" geom2="object" data="found" num="1"/>
    <contact name="touch22" geom1="unit22" geom2="object" data="found" num="1"/>
    <contact name="touch23" geom1="unit23" geom2="object" data="found" num="1"/>
  </sensor>
</mujoco>
