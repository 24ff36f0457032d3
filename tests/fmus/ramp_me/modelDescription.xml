<?xml version="1.0" encoding="UTF-8"?>
<!--
  Test FMU (tests/fmus): a switching model with a known event time as an FMI 2.0 Model Exchange FMU
  (plants/common/fmi2_me.c). Continuous state x (an output; its initial="exact" start value sets the
  initial state), derivative der(x) = u below x_switch and gain * u at or above it. The region is a
  discrete state; one event indicator, +1 while x is in the region in use and -1 once it has left
  it (a state event; fmi2CompletedIntegratorStep also asks for a step event then, hence
  completedIntegratorStepNotNeeded="false"). Value references equal the indices of model.c's table.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ramp_me"
  guid="{7d1c0b52-5a3e-4f8e-9b61-2c4e8a0f9d17}"
  description="x' = u for x &lt; x_switch, x' = gain u for x &gt;= x_switch"
  author="lspi"
  version="1.0"
  generationTool="lspi (hand-written)"
  variableNamingConvention="structured"
  numberOfEventIndicators="1">

  <ModelExchange
    modelIdentifier="ramp_me"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="false"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always reported)"/>
    <Category name="logStatusWarning" description="Warnings and discarded status inquiries"/>
    <Category name="logCalls" description="Every FMI call (debug logging)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.25"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="x_switch" valueReference="0" causality="parameter" variability="tunable" initial="exact"
                    description="Where the speed changes">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="gain" valueReference="1" causality="parameter" variability="tunable" initial="exact"
                    description="The speed's factor at or above x_switch">
      <Real start="2"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="u" valueReference="2" causality="input" variability="continuous"
                    description="Speed below x_switch">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="x" valueReference="3" causality="output" variability="continuous" initial="exact"
                    description="Position; its start value is the initial position">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="der(x)" valueReference="4" causality="local" variability="continuous"
                    description="Time derivative of x">
      <Real derivative="4"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="5" dependencies="3 4"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
