<?xml version="1.0" encoding="UTF-8"?>
<!--
  Car on the hill (lspi). Value references equal the indices of the table in model.c.

  Initialization: the state (p, p_dot) starts from the fixed parameters (p0, p_dot0), taken as
  given at fmi2ExitInitializationMode. Set them after fmi2Instantiate or fmi2Reset and before
  fmi2ExitInitializationMode. fmi2Reset restores every variable, parameters included, to its start
  value.

  Stepping: fmi2DoStep integrates the communication step with fixed-step RK4 in n_substeps equal
  sub-steps, holding the input constant. H'' jumps at p = 0; a sub-step that crosses p = 0 is split
  there (located by bisection) so that RK4 keeps its order. The state is never limited: rewards and
  termination (p < -1, |p_dot| > 3, p >= 1) belong to the task, not to the FMU.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="car_on_hill"
  guid="{758de870-e295-45a8-b37b-f98b7b5f80c2}"
  description="Car on the hill H(p) = p^2 + p (p &lt; 0), p/sqrt(1 + 5 p^2) (p &gt;= 0): p'' = (u/m - g H'(p) - p'^2 H'(p) H''(p))/(1 + H'(p)^2); u saturated to [-u_max, u_max]."
  author="lspi"
  version="1.0"
  generationTool="lspi (hand-written)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="car_on_hill"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="false"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always reported)"/>
    <Category name="logStatusWarning" description="Warnings and discarded status inquiries"/>
    <Category name="logCalls" description="Every FMI call (debug logging)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.1"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="m" valueReference="0" causality="parameter" variability="tunable" initial="exact"
                    description="Mass of the car (must be > 0)">
      <Real unit="kg" start="1" min="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="g" valueReference="1" causality="parameter" variability="tunable" initial="exact"
                    description="Gravitational acceleration">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="u_max" valueReference="2" causality="parameter" variability="tunable" initial="exact"
                    description="Input saturation: u is limited to [-u_max, u_max]">
      <Real unit="N" start="4" min="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="p0" valueReference="3" causality="parameter" variability="fixed" initial="exact"
                    description="Initial position (default: bottom of the valley), used at fmi2ExitInitializationMode">
      <Real unit="m" start="-0.5"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="p_dot0" valueReference="4" causality="parameter" variability="fixed" initial="exact"
                    description="Initial velocity, used at fmi2ExitInitializationMode">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="u" valueReference="5" causality="input" variability="continuous"
                    description="Horizontal force (saturated to [-u_max, u_max]; held constant over a step)">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="p" valueReference="6" causality="output" variability="continuous" initial="calculated"
                    description="Horizontal position">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="p_dot" valueReference="7" causality="output" variability="continuous" initial="calculated"
                    description="Horizontal velocity">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="n_substeps" valueReference="8" causality="parameter" variability="fixed" initial="exact"
                    description="Number of equal RK4 sub-steps per communication step">
      <Integer start="10" min="1" max="1000000"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7" dependencies="4"/>
      <Unknown index="8" dependencies="5"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
