<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="vendorcar" guid="{mmd-test-vendor-1}"
    description="linear bicycle, test FMU of mmd" generationTool="hand written (tests/fmu)"
    version="1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="vendorcar"/>
  <UnitDefinitions>
    <Unit name="N"/><Unit name="N.m"/><Unit name="N/rad"/><Unit name="deg"/><Unit name="kg"/><Unit name="kg.m2"/><Unit name="km/h"/><Unit name="m"/><Unit name="m/s"/><Unit name="m/s2"/><Unit name="rad"/><Unit name="rad/s"/>
  </UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="m" valueReference="0" description="total mass" causality="parameter" variability="fixed">
      <Real start="1707" unit="kg" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="lf" valueReference="1" description="CG to front axle" causality="parameter" variability="fixed">
      <Real start="1.014" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="lr" valueReference="2" description="CG to rear axle" causality="parameter" variability="fixed">
      <Real start="1.676" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Izz" valueReference="3" causality="parameter" variability="fixed">
      <Real start="2901" unit="kg.m2" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Cf" valueReference="4" causality="parameter" variability="fixed">
      <Real start="79345" unit="N/rad" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Cr" valueReference="5" causality="parameter" variability="fixed">
      <Real start="59545" unit="N/rad" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="i_steer" valueReference="6" causality="parameter" variability="fixed">
      <Real start="16" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="r_dyn" valueReference="7" causality="parameter" variability="fixed">
      <Real start="0.33" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="track_w" valueReference="8" causality="parameter" variability="fixed">
      <Real start="1.54" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="width_veh" valueReference="9" causality="parameter" variability="fixed">
      <Real start="1.85" unit="m" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="10" causality="local" variability="continuous">
      <Real start="20" unit="m/s" nominal="20"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="11" description="SAE" causality="local" variability="continuous">
      <Real start="0" unit="m/s" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="psidot" valueReference="12" description="SAE" causality="local" variability="continuous">
      <Real start="0" unit="rad/s" nominal="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="X" valueReference="13" causality="local" variability="continuous">
      <Real start="0" unit="m" nominal="100"/>
    </ScalarVariable>
    <ScalarVariable name="Y" valueReference="14" causality="local" variability="continuous">
      <Real start="0" unit="m" nominal="100"/>
    </ScalarVariable>
    <ScalarVariable name="psi" valueReference="15" description="SAE" causality="local" variability="continuous">
      <Real start="0" unit="rad" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="der(u)" valueReference="16" causality="local" variability="continuous">
      <Real derivative="11"/>
    </ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="17" causality="local" variability="continuous">
      <Real derivative="12"/>
    </ScalarVariable>
    <ScalarVariable name="der(psidot)" valueReference="18" causality="local" variability="continuous">
      <Real derivative="13"/>
    </ScalarVariable>
    <ScalarVariable name="der(X)" valueReference="19" causality="local" variability="continuous">
      <Real derivative="14"/>
    </ScalarVariable>
    <ScalarVariable name="der(Y)" valueReference="20" causality="local" variability="continuous">
      <Real derivative="15"/>
    </ScalarVariable>
    <ScalarVariable name="der(psi)" valueReference="21" causality="local" variability="continuous">
      <Real derivative="16"/>
    </ScalarVariable>
    <ScalarVariable name="SWA" valueReference="22" description="steering-wheel angle, SAE (right +)" causality="input" variability="continuous">
      <Real start="0" unit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="Mz_ext" valueReference="23" description="SAE" causality="input" variability="continuous">
      <Real start="0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="T_RL" valueReference="24" causality="input" variability="continuous">
      <Real start="0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="T_RR" valueReference="25" causality="input" variability="continuous">
      <Real start="0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="ax" valueReference="26" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="ay_sae" valueReference="27" causality="output" variability="continuous">
      <Real unit="m/s2" nominal="5"/>
    </ScalarVariable>
    <ScalarVariable name="Mz_tire" valueReference="28" description="SAE" causality="output" variability="continuous">
      <Real unit="N.m" nominal="10000"/>
    </ScalarVariable>
    <ScalarVariable name="Fy_FL" valueReference="29" description="SAE" causality="output" variability="continuous">
      <Real unit="N" nominal="10000"/>
    </ScalarVariable>
    <ScalarVariable name="Fy_FR" valueReference="30" description="SAE" causality="output" variability="continuous">
      <Real unit="N" nominal="10000"/>
    </ScalarVariable>
    <ScalarVariable name="Fy_RL" valueReference="31" description="SAE" causality="output" variability="continuous">
      <Real unit="N" nominal="10000"/>
    </ScalarVariable>
    <ScalarVariable name="Fy_RR" valueReference="32" description="SAE" causality="output" variability="continuous">
      <Real unit="N" nominal="10000"/>
    </ScalarVariable>
    <ScalarVariable name="speed_kph" valueReference="33" causality="output" variability="continuous">
      <Real unit="km/h" nominal="70"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
    </Outputs>
    <Derivatives>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
