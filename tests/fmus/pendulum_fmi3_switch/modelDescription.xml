<?xml version="1.0" encoding="UTF-8"?>
<!--
  Test FMU (tests/fmus, issue 12): pendulum_switch as an FMI 3.0 co-simulation FMU
  (plants/common/fmi3_cosim.c): the DC-motor pendulum driven by a Boolean switch u_positive, +u_max
  when true, -u_max when false (bang-bang). Same variables, value references, start values and
  equations as the FMI 2.0 plants otherwise, so its trajectories are the shipped pendulum's with
  u = +-3 V bit for bit; the fixed Boolean parameter reversed (default false) swaps the two voltages.
  Value references 0..15 equal the indices of the model table; 16 is the independent variable time,
  which the FMI 3.0 wrapper adds.

  Initialization: the state (alpha, alpha_dot) starts from the fixed parameters (alpha0, alpha_dot0) at
  fmi3ExitInitializationMode; set them after fmi3InstantiateCoSimulation or fmi3Reset. fmi3Reset
  restores every variable to its start value.

  Stepping: fmi3DoStep integrates with fixed-step RK4 in n_substeps (Int32) equal sub-steps, holding
  the input constant; afterwards alpha is wrapped into [-pi, pi) and alpha_dot clipped to
  [-omega_max, omega_max]. No event mode, no early return, no clocks.
-->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="pendulum_fmi3_switch"
  instantiationToken="{c1e7f508-93ab-4d26-8f41-0b6a2d9e7c35}"
  description="Pole on a DC motor: alpha'' = (m g l sin(alpha) - b alpha' - K^2/R alpha' + K/R u)/J, alpha = 0 upright; u saturated to [-u_max, u_max]; after each step alpha wrapped to [-pi, pi), alpha' clipped to [-omega_max, omega_max]."
  author="lspi"
  version="1.0"
  generationTool="lspi (hand-written)"
  variableNamingConvention="flat">

  <CoSimulation
    modelIdentifier="pendulum_fmi3_switch"
    needsExecutionTool="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUState="false"
    canSerializeFMUState="false"
    providesDirectionalDerivatives="false"
    providesAdjointDerivatives="false"
    providesPerElementDependencies="false"
    canHandleVariableCommunicationStepSize="true"
    maxOutputDerivativeOrder="0"
    providesIntermediateUpdate="false"
    mightReturnEarlyFromDoStep="false"
    canReturnEarlyAfterIntermediateUpdate="false"
    hasEventMode="false"
    providesEvaluateDiscreteStates="false"/>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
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
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logCalls" description="Every FMI call (debug logging)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.005"/>

  <ModelVariables>
    <Float64 name="J" valueReference="0" causality="parameter" variability="tunable" unit="kg.m2" start="1.91e-4" min="0"
             description="Moment of inertia (must be > 0)"/>
    <Float64 name="m" valueReference="1" causality="parameter" variability="tunable" unit="kg" start="0.055" min="0"
             description="Mass of the pole"/>
    <Float64 name="g" valueReference="2" causality="parameter" variability="tunable" unit="m/s2" start="9.81"
             description="Gravitational acceleration"/>
    <Float64 name="l" valueReference="3" causality="parameter" variability="tunable" unit="m" start="0.042" min="0"
             description="Distance from the axis to the centre of mass"/>
    <Float64 name="b" valueReference="4" causality="parameter" variability="tunable" unit="N.m.s/rad" start="3e-6" min="0"
             description="Viscous damping"/>
    <Float64 name="K" valueReference="5" causality="parameter" variability="tunable" unit="N.m/A" start="0.0536"
             description="Torque constant"/>
    <Float64 name="R" valueReference="6" causality="parameter" variability="tunable" unit="Ohm" start="9.5" min="0"
             description="Rotor resistance (must be > 0)"/>
    <Float64 name="u_max" valueReference="7" causality="parameter" variability="tunable" unit="V" start="3" min="0"
             description="Input saturation: u is limited to [-u_max, u_max]"/>
    <Float64 name="omega_max" valueReference="8" causality="parameter" variability="tunable" unit="rad/s"
             start="47.12388980384689674" min="0"
             description="Velocity limit: alpha_dot is clipped to [-omega_max, omega_max] after each step (must be > 0)"/>
    <Float64 name="alpha0" valueReference="9" causality="parameter" variability="fixed" unit="rad"
             start="-3.14159265358979323846"
             description="Initial angle (0 upright; default hanging down), used at fmi3ExitInitializationMode"/>
    <Float64 name="alpha_dot0" valueReference="10" causality="parameter" variability="fixed" unit="rad/s" start="0"
             description="Initial angular velocity, used at fmi3ExitInitializationMode"/>
    <Boolean name="u_positive" valueReference="11" causality="input" variability="discrete" start="false"
             description="Motor switch: +u_max when true, -u_max when false (held constant over a step)"/>
    <Float64 name="alpha" valueReference="12" causality="output" variability="continuous" initial="calculated" unit="rad"
             description="Angle, 0 upright, in [-pi, pi) after every step"/>
    <Float64 name="alpha_dot" valueReference="13" causality="output" variability="continuous" initial="calculated"
             unit="rad/s" description="Angular velocity, in [-omega_max, omega_max] after every step"/>
    <Int32 name="n_substeps" valueReference="14" causality="parameter" variability="fixed" start="1" min="1" max="1000000"
           description="Number of equal RK4 sub-steps per communication step"/>
    <Boolean name="reversed" valueReference="15" causality="parameter" variability="fixed" start="false"
             description="Swaps the switch's voltages: -u_max when u_positive is true, +u_max when false"/>
    <Float64 name="time" valueReference="16" causality="independent" variability="continuous" unit="s"
             description="Simulation time"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <InitialUnknown valueReference="12" dependencies="9"/>
    <InitialUnknown valueReference="13" dependencies="10"/>
  </ModelStructure>

</fmiModelDescription>
