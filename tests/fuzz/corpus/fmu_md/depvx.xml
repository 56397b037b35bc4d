<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="bicycle" guid="{mmd-test-bicycle-1}"
    description="linear bicycle, test FMU of mmd" generationTool="hand written (tests/fmu)"
    version="1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="bicycle"/>
  <UnitDefinitions>
    <Unit name="N"/><Unit name="N.m"/><Unit name="N/rad"/><Unit name="kg"/><Unit name="kg.m2"/><Unit name="m"/><Unit name="m/s"/><Unit name="m/s2"/><Unit name="rad"/><Unit name="rad/s"/>
  </UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="mass" valueReference="0" description="total mass" causality="parameter" variability="fixed">
      <Real start="1707" unit="kg" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="wheelbase" valueReference="1" causality="parameter" variability="fixed">
      <Real start="2.69" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="cg_to_front" valueReference="2" description="CG to front axle" causality="parameter" variability="fixed">
      <Real start="1.014" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="yaw_inertia" valueReference="3" causality="parameter" variability="fixed">
      <Real start="2901" unit="kg.m2" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="cf" valueReference="4" description="cornering stiffness per front tire" causality="parameter" variability="fixed">
      <Real start="79345" unit="N/rad" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="cr" valueReference="5" description="cornering stiffness per rear tire" causality="parameter" variability="fixed">
      <Real start="59545" unit="N/rad" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="steering_ratio" valueReference="6" causality="parameter" variability="fixed">
      <Real start="16" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_radius" valueReference="7" causality="parameter" variability="fixed">
      <Real start="0.33" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="track" valueReference="8" causality="parameter" variability="fixed">
      <Real start="1.54" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="width" valueReference="9" causality="parameter" variability="fixed">
      <Real start="1.85" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="vx" valueReference="10" causality="output" variability="continuous" initial="exact">
      <Real start="20" unit="m/s" nominal="20"/>
    </ScalarVariable>
    <ScalarVariable name="vy" valueReference="11" causality="output" variability="continuous" initial="exact">
      <Real start="0" unit="m/s" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="r" valueReference="12" description="yaw rate" causality="output" variability="continuous" initial="exact">
      <Real start="0" unit="rad/s" nominal="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="der(vx)" valueReference="13" causality="local" variability="continuous">
      <Real derivative="11"/>
    </ScalarVariable>
    <ScalarVariable name="der(vy)" valueReference="14" causality="local" variability="continuous">
      <Real derivative="12"/>
    </ScalarVariable>
    <ScalarVariable name="der(r)" valueReference="15" causality="local" variability="continuous">
      <Real derivative="13"/>
    </ScalarVariable>
    <ScalarVariable name="steer" valueReference="16" causality="input" variability="continuous">
      <Real start="0" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="mz_ext" valueReference="17" causality="input" variability="continuous">
      <Real start="0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="drive" valueReference="18" causality="input" variability="continuous">
      <Real start="0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="ax" valueReference="19" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="ay" valueReference="20" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="mz_tire" valueReference="21" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="fy_front" valueReference="22" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="fy_rear" valueReference="23" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="roll" valueReference="24" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="11" dependencies="11 17"/>
      <Unknown index="12" dependencies="12"/>
      <Unknown index="13" dependencies="13"/>
      <Unknown index="20" dependencies="19"/>
      <Unknown index="21" dependencies="11 12 13 17"/>
      <Unknown index="22" dependencies="11 12 13 17"/>
      <Unknown index="23" dependencies="11 12 13 17"/>
      <Unknown index="24" dependencies="11 12 13"/>
      <Unknown index="25" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
