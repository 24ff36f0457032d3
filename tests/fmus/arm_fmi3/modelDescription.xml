<?xml version="1.0" encoding="UTF-8"?>
<!--
  Test FMU (tests/fmus): the two-link arm of plants/two_link_arm as an FMI 3.0 co-simulation FMU
  (plants/common/fmi3_cosim.c), for the native FMI 3.0 host with several Float64 inputs
  (Fmi3VectorSimulator). Same variables, value references, start values and equations (arm_model.h)
  as the FMI 2.0 plant, so its trajectories are the same bit for bit. Value references 0..23 equal
  the indices of the model's table; 24 is the independent variable time, which the FMI 3.0 wrapper
  adds. Types in FMI 3.0 terms: Real -> Float64, Integer (n_substeps) -> Int32.

  Initialization: the state (alpha1, alpha1_dot, alpha2, alpha2_dot) starts from the fixed parameters
  (alpha1_0, alpha1_dot0, alpha2_0, alpha2_dot0) at fmi3ExitInitializationMode. fmi3Reset restores
  every variable to its start value.

  Stepping: fmi3DoStep integrates with fixed-step RK4 in n_substeps (Int32, default 10) equal
  sub-steps, both torques held constant; afterwards both angles are wrapped into [-pi, pi) and both
  velocities clipped to [-omega_max, omega_max]. No event mode, no early return, no clocks.
-->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="arm_fmi3"
  instantiationToken="{4d2b8f61-9a3e-4c57-b1d0-7e6f2a9c5b13}"
  description="Two-link planar manipulator in the horizontal plane (no gravity), after the two-link manipulator example of Busoniu, Babuska, De Schutter and Ernst (2010), Reinforcement Learning and Dynamic Programming Using Function Approximators, CRC Press. Constants (the project lead's recollection of the book's, NOT verified against it): l1 = l2 = 0.4 m, m1 = 1.25 kg, m2 = 0.8 kg, I1 = 0.066 kg m2, I2 = 0.043 kg m2, c1 = c2 = 0.2 m, b1 = 0.08, b2 = 0.02 kg/s, |tau1| &lt;= 1.5 N m, |tau2| &lt;= 1 N m, |alpha_dot| &lt;= 2 pi rad/s, dt = 0.05 s. M(alpha) alpha'' + C(alpha, alpha') alpha' = tau with M = [P1 + P2 + 2 P3 cos a2, P2 + P3 cos a2; P2 + P3 cos a2, P2], C = [b1 - P3 a2' sin a2, -P3 (a1' + a2') sin a2; P3 a1' sin a2, b2], P1 = m1 c1^2 + m2 l1^2 + I1, P2 = m2 c2^2 + I2, P3 = m2 l1 c2; angles wrapped to [-pi, pi) and velocities clipped after each step."
  author="lspi"
  version="1.0"
  generationTool="lspi (hand-written)"
  variableNamingConvention="flat">

  <CoSimulation
    modelIdentifier="arm_fmi3"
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
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="kg.m2/s"><BaseUnit kg="1" m="2" s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always reported)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logCalls" description="Every FMI call (debug logging)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.05"/>

  <ModelVariables>
    <Float64 name="l1" valueReference="0" causality="parameter" variability="tunable" unit="m" start="0.4" min="0" description="Length of link 1, joint 1 to joint 2 (must be &gt; 0; Busoniu et al. 2010 as recalled, unverified: 0.4 m)"/>
    <Float64 name="l2" valueReference="1" causality="parameter" variability="tunable" unit="m" start="0.4" min="0" description="Length of link 2 (geometry only: the dynamics use c2 and I2; recalled, unverified: 0.4 m)"/>
    <Float64 name="m1" valueReference="2" causality="parameter" variability="tunable" unit="kg" start="1.25" min="0" description="Mass of link 1 (recalled, unverified: 1.25 kg)"/>
    <Float64 name="m2" valueReference="3" causality="parameter" variability="tunable" unit="kg" start="0.8" min="0" description="Mass of link 2 (recalled, unverified: 0.8 kg)"/>
    <Float64 name="I1" valueReference="4" causality="parameter" variability="tunable" unit="kg.m2" start="0.066" min="0" description="Inertia of link 1 about its centre of mass (recalled, unverified: 0.066 kg m2)"/>
    <Float64 name="I2" valueReference="5" causality="parameter" variability="tunable" unit="kg.m2" start="0.043" min="0" description="Inertia of link 2 about its centre of mass (must be &gt; 0; recalled, unverified: 0.043 kg m2)"/>
    <Float64 name="c1" valueReference="6" causality="parameter" variability="tunable" unit="m" start="0.2" min="0" description="Distance joint 1 to the centre of mass of link 1 (recalled, unverified: 0.2 m)"/>
    <Float64 name="c2" valueReference="7" causality="parameter" variability="tunable" unit="m" start="0.2" min="0" description="Distance joint 2 to the centre of mass of link 2 (recalled, unverified: 0.2 m)"/>
    <Float64 name="b1" valueReference="8" causality="parameter" variability="tunable" unit="kg.m2/s" start="0.08" min="0" description="Viscous damping of joint 1, torque per rad/s (recalled, unverified: 0.08)"/>
    <Float64 name="b2" valueReference="9" causality="parameter" variability="tunable" unit="kg.m2/s" start="0.02" min="0" description="Viscous damping of joint 2, torque per rad/s (recalled, unverified: 0.02)"/>
    <Float64 name="tau1_max" valueReference="10" causality="parameter" variability="tunable" unit="N.m" start="1.5" min="0" description="Saturation of tau1 to [-tau1_max, tau1_max] (recalled, unverified: 1.5 N m)"/>
    <Float64 name="tau2_max" valueReference="11" causality="parameter" variability="tunable" unit="N.m" start="1" min="0" description="Saturation of tau2 to [-tau2_max, tau2_max] (recalled, unverified: 1 N m)"/>
    <Float64 name="omega_max" valueReference="12" causality="parameter" variability="tunable" unit="rad/s" start="6.283185307179586" min="0" description="Joint velocities are clipped to [-omega_max, omega_max] after every step (must be &gt; 0; recalled, unverified: 2 pi rad/s)"/>
    <Float64 name="alpha1_0" valueReference="13" causality="parameter" variability="fixed" unit="rad" start="0" description="Initial angle of joint 1, used at fmi3ExitInitializationMode"/>
    <Float64 name="alpha1_dot0" valueReference="14" causality="parameter" variability="fixed" unit="rad/s" start="0" description="Initial velocity of joint 1, used at fmi3ExitInitializationMode"/>
    <Float64 name="alpha2_0" valueReference="15" causality="parameter" variability="fixed" unit="rad" start="0" description="Initial angle of joint 2 (relative to link 1), used at fmi3ExitInitializationMode"/>
    <Float64 name="alpha2_dot0" valueReference="16" causality="parameter" variability="fixed" unit="rad/s" start="0" description="Initial velocity of joint 2, used at fmi3ExitInitializationMode"/>
    <Float64 name="tau1" valueReference="17" causality="input" variability="continuous" unit="N.m" start="0" description="Torque at joint 1 (saturated to [-tau1_max, tau1_max]; held constant over a step)"/>
    <Float64 name="tau2" valueReference="18" causality="input" variability="continuous" unit="N.m" start="0" description="Torque at joint 2 (saturated to [-tau2_max, tau2_max]; held constant over a step)"/>
    <Float64 name="alpha1" valueReference="19" causality="output" variability="continuous" initial="calculated" unit="rad" description="Angle of link 1, in [-pi, pi) after every step"/>
    <Float64 name="alpha1_dot" valueReference="20" causality="output" variability="continuous" initial="calculated" unit="rad/s" description="Angular velocity of joint 1, in [-omega_max, omega_max] after every step"/>
    <Float64 name="alpha2" valueReference="21" causality="output" variability="continuous" initial="calculated" unit="rad" description="Angle of link 2 relative to link 1, in [-pi, pi) after every step"/>
    <Float64 name="alpha2_dot" valueReference="22" causality="output" variability="continuous" initial="calculated" unit="rad/s" description="Angular velocity of joint 2, in [-omega_max, omega_max] after every step"/>
    <Int32 name="n_substeps" valueReference="23" causality="parameter" variability="fixed" start="10" min="1" max="1000000" description="Number of equal RK4 sub-steps per communication step"/>
    <Float64 name="time" valueReference="24" causality="independent" variability="continuous" unit="s"
             description="Simulation time"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="19" dependencies=""/>
    <Output valueReference="20" dependencies=""/>
    <Output valueReference="21" dependencies=""/>
    <Output valueReference="22" dependencies=""/>
    <InitialUnknown valueReference="19" dependencies="13"/>
    <InitialUnknown valueReference="20" dependencies="14"/>
    <InitialUnknown valueReference="21" dependencies="15"/>
    <InitialUnknown valueReference="22" dependencies="16"/>
  </ModelStructure>

</fmiModelDescription>
