<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="bicycle3" instantiationToken="{mmd-test-bicycle3-1}"
    description="linear bicycle, test FMU of mmd (FMI 3.0)" generationTool="hand written (tests/fmu)"
    version="1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="bicycle3"/>
  <UnitDefinitions>
    <Unit name="N"/>
    <Unit name="N.m"/>
    <Unit name="N/rad"/>
    <Unit name="kg"/>
    <Unit name="kg.m2"/>
    <Unit name="m"/>
    <Unit name="m/s"/>
    <Unit name="m/s2"/>
    <Unit name="rad"/>
    <Unit name="rad/s"/>
  </UnitDefinitions>
  <ModelVariables>
    <Float64 name="mass" valueReference="0" description="total mass" causality="parameter" variability="fixed" start="1707" unit="kg" min="0"/>
    <Float64 name="wheelbase" valueReference="1" causality="parameter" variability="fixed" start="2.69" unit="m" min="0"/>
    <Float64 name="cg_to_front" valueReference="2" description="CG to front axle" causality="parameter" variability="fixed" start="1.014" unit="m" min="0"/>
    <Float64 name="yaw_inertia" valueReference="3" causality="parameter" variability="fixed" start="2901" unit="kg.m2" min="0"/>
    <Float64 name="cf" valueReference="4" description="cornering stiffness per front tire" causality="parameter" variability="fixed" start="79345" unit="N/rad" min="0"/>
    <Float64 name="cr" valueReference="5" description="cornering stiffness per rear tire" causality="parameter" variability="fixed" start="59545" unit="N/rad" min="0"/>
    <Float64 name="steering_ratio" valueReference="6" causality="parameter" variability="fixed" start="16" min="0"/>
    <Float64 name="wheel_radius" valueReference="7" causality="parameter" variability="fixed" start="0.33" unit="m" min="0"/>
    <Float64 name="track" valueReference="8" causality="parameter" variability="fixed" start="1.54" unit="m" min="0"/>
    <Float64 name="width" valueReference="9" causality="parameter" variability="fixed" start="1.85" unit="m" min="0"/>
    <Float64 name="vx" valueReference="10" causality="output" variability="continuous" initial="exact" start="20" unit="m/s" nominal="20"/>
    <Float64 name="vy" valueReference="11" causality="output" variability="continuous" initial="exact" start="0" unit="m/s" nominal="1"/>
    <Float64 name="r" valueReference="12" description="yaw rate" causality="output" variability="continuous" initial="exact" start="0" unit="rad/s" nominal="0.5"/>
    <Float64 name="der(vx)" valueReference="13" causality="local" variability="continuous" derivative="10"/>
    <Float64 name="der(vy)" valueReference="14" causality="local" variability="continuous" derivative="11"/>
    <Float64 name="der(r)" valueReference="15" causality="local" variability="continuous" derivative="12"/>
    <Float64 name="steer" valueReference="16" causality="input" variability="continuous" start="0" unit="rad"/>
    <Float64 name="mz_ext" valueReference="17" causality="input" variability="continuous" start="0" unit="N.m"/>
    <Float64 name="drive" valueReference="18" causality="input" variability="continuous" start="0" unit="N.m"/>
    <Float64 name="ax" valueReference="19" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="ay" valueReference="20" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="mz_tire" valueReference="21" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="fy_front" valueReference="22" causality="output" variability="continuous" unit="N"/>
    <Float64 name="fy_rear" valueReference="23" causality="output" variability="continuous" unit="N"/>
    <Float64 name="roll" valueReference="24" causality="output" variability="continuous" unit="rad"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1e300"/>
    <Output valueReference="11"/>
    <Output valueReference="12"/>
    <Output valueReference="19"/>
    <Output valueReference="20"/>
    <Output valueReference="21"/>
    <Output valueReference="22"/>
    <Output valueReference="23"/>
    <Output valueReference="24"/>
    <ContinuousStateDerivative valueReference="13"/>
    <ContinuousStateDerivative valueReference="14"/>
    <ContinuousStateDerivative valueReference="15"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
  </ModelStructure>
</fmiModelDescription>
