<?xml version="1.0" encoding="UTF-8"?>
<!--
  Test FMU (tests/fmus, issue 12): the DC-motor pendulum of plants/dc_motor_pendulum driven by a
  Boolean switch u_positive: the voltage is +u_max when true, -u_max when false (bang-bang). Same
  table otherwise (pendulum_model.h), same equations and wrapper: its trajectories are the shipped
  plant's with u = +-3 V bit for bit.

  Initialization: the state (alpha, alpha_dot) starts from the fixed parameters (alpha0, alpha_dot0),
  taken as given (no wrapping or clipping) at fmi2ExitInitializationMode. Set them after
  fmi2Instantiate or fmi2Reset and before fmi2ExitInitializationMode. fmi2Reset restores every
  variable, parameters included, to its start value.

  The fixed Boolean parameter reversed (default false) swaps the two voltages.

  Stepping: fmi2DoStep integrates the communication step with fixed-step RK4 in n_substeps equal
  sub-steps, holding the input constant; afterwards alpha is wrapped into [-pi, pi) and alpha_dot
  clipped to [-omega_max, omega_max].
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="pendulum_switch"
  guid="{b4f29a61-0d7e-4c3b-9e85-6a1f2c7d8e03}"
  description="Pole on a DC motor: alpha'' = (m g l sin(alpha) - b alpha' - K^2/R alpha' + K/R u)/J, alpha = 0 upright; u saturated to [-u_max, u_max]; after each step alpha wrapped to [-pi, pi), alpha' clipped to [-omega_max, omega_max]."
  author="lspi"
  version="1.0"
  generationTool="lspi (hand-written)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="pendulum_switch"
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
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m/A"><BaseUnit kg="1" m="2" s="-2" A="-1"/></Unit>
    <Unit name="Ohm"><BaseUnit kg="1" m="2" s="-3" A="-2"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always reported)"/>
    <Category name="logStatusWarning" description="Warnings and discarded status inquiries"/>
    <Category name="logCalls" description="Every FMI call (debug logging)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.005"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="J" valueReference="0" causality="parameter" variability="tunable" initial="exact"
                    description="Moment of inertia (must be > 0)">
      <Real unit="kg.m2" start="1.91e-4" min="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="m" valueReference="1" causality="parameter" variability="tunable" initial="exact"
                    description="Mass of the pole">
      <Real unit="kg" start="0.055" min="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="g" valueReference="2" causality="parameter" variability="tunable" initial="exact"
                    description="Gravitational acceleration">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="l" valueReference="3" causality="parameter" variability="tunable" initial="exact"
                    description="Distance from the axis to the centre of mass">
      <Real unit="m" start="0.042" min="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="b" valueReference="4" causality="parameter" variability="tunable" initial="exact"
                    description="Viscous damping">
      <Real unit="N.m.s/rad" start="3e-6" min="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="K" valueReference="5" causality="parameter" variability="tunable" initial="exact"
                    description="Torque constant">
      <Real unit="N.m/A" start="0.0536"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="R" valueReference="6" causality="parameter" variability="tunable" initial="exact"
                    description="Rotor resistance (must be > 0)">
      <Real unit="Ohm" start="9.5" min="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="u_max" valueReference="7" causality="parameter" variability="tunable" initial="exact"
                    description="Input saturation: u is limited to [-u_max, u_max]">
      <Real unit="V" start="3" min="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="omega_max" valueReference="8" causality="parameter" variability="tunable" initial="exact"
                    description="Velocity limit: alpha_dot is clipped to [-omega_max, omega_max] after each step (must be > 0)">
      <Real unit="rad/s" start="47.12388980384689674" min="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="alpha0" valueReference="9" causality="parameter" variability="fixed" initial="exact"
                    description="Initial angle (0 upright; default hanging down), used at fmi2ExitInitializationMode">
      <Real unit="rad" start="-3.14159265358979323846"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="alpha_dot0" valueReference="10" causality="parameter" variability="fixed" initial="exact"
                    description="Initial angular velocity, used at fmi2ExitInitializationMode">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="u_positive" valueReference="11" causality="input" variability="discrete"
                    description="Motor switch: +u_max when true, -u_max when false (held constant over a step)">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="alpha" valueReference="12" causality="output" variability="continuous" initial="calculated"
                    description="Angle, 0 upright, in [-pi, pi) after every step">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="alpha_dot" valueReference="13" causality="output" variability="continuous" initial="calculated"
                    description="Angular velocity, in [-omega_max, omega_max] after every step">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="n_substeps" valueReference="14" causality="parameter" variability="fixed" initial="exact"
                    description="Number of equal RK4 sub-steps per communication step">
      <Integer start="1" min="1" max="1000000"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="reversed" valueReference="15" causality="parameter" variability="fixed" initial="exact"
                    description="Swaps the switch's voltages: -u_max when u_positive is true, +u_max when false">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="13" dependencies="10"/>
      <Unknown index="14" dependencies="11"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
