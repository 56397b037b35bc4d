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
