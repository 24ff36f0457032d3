<?xml version="1.0" encoding="UTF-8"?>
<!--
  Test FMU (tests/fmus): the two-link arm of plants/two_link_arm as an FMI 2.0 Model Exchange FMU
  (plants/common/fmi2_me.c), with the shipped plant's variables and equations (arm_model.h with
  ARM_MODEL_EXCHANGE). Continuous states alpha1, alpha1_dot, alpha2, alpha2_dot (outputs), set at
  initialization from the start parameters; the importer integrates der(...). The shipped plant's
  wrapping of the angles and clipping of the velocities after every communication step happen here
  at time events every sample_period seconds (default 0.05 s, the shipped plant's step), so a
  fixed-step RK4 importer with the CS FMU's 10 sub-steps reproduces its trajectory.
  Value references equal the indices of arm_model.h's table.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="arm_me"
  guid="{3c7a9e14-6b2d-4f80-a5e1-9d4b2c7f0e38}"
  description="Two-link planar manipulator in the horizontal plane (no gravity), after the two-link manipulator example of Busoniu, Babuska, De Schutter and Ernst (2010), Reinforcement Learning and Dynamic Programming Using Function Approximators, CRC Press. Constants (the project lead's recollection of the book's, NOT verified against it): l1 = l2 = 0.4 m, m1 = 1.25 kg, m2 = 0.8 kg, I1 = 0.066 kg m2, I2 = 0.043 kg m2, c1 = c2 = 0.2 m, b1 = 0.08, b2 = 0.02 kg/s, |tau1| &lt;= 1.5 N m, |tau2| &lt;= 1 N m, |alpha_dot| &lt;= 2 pi rad/s, dt = 0.05 s. M(alpha) alpha'' + C(alpha, alpha') alpha' = tau with M = [P1 + P2 + 2 P3 cos a2, P2 + P3 cos a2; P2 + P3 cos a2, P2], C = [b1 - P3 a2' sin a2, -P3 (a1' + a2') sin a2; P3 a1' sin a2, b2], P1 = m1 c1^2 + m2 l1^2 + I1, P2 = m2 c2^2 + I2, P3 = m2 l1 c2; angles wrapped to [-pi, pi) and velocities clipped after each step."
  author="lspi"
  version="1.0"
  generationTool="lspi (hand-written)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="arm_me"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="false"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="kg.m2/s"><BaseUnit kg="1" m="2" s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always reported)"/>
    <Category name="logStatusWarning" description="Warnings and discarded status inquiries"/>
    <Category name="logCalls" description="Every FMI call (debug logging)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.05"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="l1" valueReference="0" causality="parameter" variability="tunable" initial="exact"
                    description="Length of link 1, joint 1 to joint 2 (must be > 0; Busoniu et al. 2010 as recalled, unverified: 0.4 m)">
      <Real unit="m" start="0.4" min="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="l2" valueReference="1" causality="parameter" variability="tunable" initial="exact"
                    description="Length of link 2 (geometry only: the dynamics use c2 and I2; recalled, unverified: 0.4 m)">
      <Real unit="m" start="0.4" min="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="m1" valueReference="2" causality="parameter" variability="tunable" initial="exact"
                    description="Mass of link 1 (recalled, unverified: 1.25 kg)">
      <Real unit="kg" start="1.25" min="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="m2" valueReference="3" causality="parameter" variability="tunable" initial="exact"
                    description="Mass of link 2 (recalled, unverified: 0.8 kg)">
      <Real unit="kg" start="0.8" min="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="I1" valueReference="4" causality="parameter" variability="tunable" initial="exact"
                    description="Inertia of link 1 about its centre of mass (recalled, unverified: 0.066 kg m2)">
      <Real unit="kg.m2" start="0.066" min="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="I2" valueReference="5" causality="parameter" variability="tunable" initial="exact"
                    description="Inertia of link 2 about its centre of mass (must be > 0; recalled, unverified: 0.043 kg m2)">
      <Real unit="kg.m2" start="0.043" min="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="c1" valueReference="6" causality="parameter" variability="tunable" initial="exact"
                    description="Distance joint 1 to the centre of mass of link 1 (recalled, unverified: 0.2 m)">
      <Real unit="m" start="0.2" min="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="c2" valueReference="7" causality="parameter" variability="tunable" initial="exact"
                    description="Distance joint 2 to the centre of mass of link 2 (recalled, unverified: 0.2 m)">
      <Real unit="m" start="0.2" min="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="b1" valueReference="8" causality="parameter" variability="tunable" initial="exact"
                    description="Viscous damping of joint 1, torque per rad/s (recalled, unverified: 0.08)">
      <Real unit="kg.m2/s" start="0.08" min="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="b2" valueReference="9" causality="parameter" variability="tunable" initial="exact"
                    description="Viscous damping of joint 2, torque per rad/s (recalled, unverified: 0.02)">
      <Real unit="kg.m2/s" start="0.02" min="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="tau1_max" valueReference="10" causality="parameter" variability="tunable" initial="exact"
                    description="Saturation of tau1 to [-tau1_max, tau1_max] (recalled, unverified: 1.5 N m)">
      <Real unit="N.m" start="1.5" min="0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="tau2_max" valueReference="11" causality="parameter" variability="tunable" initial="exact"
                    description="Saturation of tau2 to [-tau2_max, tau2_max] (recalled, unverified: 1 N m)">
      <Real unit="N.m" start="1" min="0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="omega_max" valueReference="12" causality="parameter" variability="tunable" initial="exact"
                    description="Joint velocities are clipped to [-omega_max, omega_max] after every step (must be > 0; recalled, unverified: 2 pi rad/s)">
      <Real unit="rad/s" start="6.283185307179586" min="0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="alpha1_0" valueReference="13" causality="parameter" variability="fixed" initial="exact"
                    description="Initial angle of joint 1, used at fmi2ExitInitializationMode">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="alpha1_dot0" valueReference="14" causality="parameter" variability="fixed" initial="exact"
                    description="Initial velocity of joint 1, used at fmi2ExitInitializationMode">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="alpha2_0" valueReference="15" causality="parameter" variability="fixed" initial="exact"
                    description="Initial angle of joint 2 (relative to link 1), used at fmi2ExitInitializationMode">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="alpha2_dot0" valueReference="16" causality="parameter" variability="fixed" initial="exact"
                    description="Initial velocity of joint 2, used at fmi2ExitInitializationMode">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="tau1" valueReference="17" causality="input" variability="continuous"
                    description="Torque at joint 1 (saturated to [-tau1_max, tau1_max]; held constant over a step)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="tau2" valueReference="18" causality="input" variability="continuous"
                    description="Torque at joint 2 (saturated to [-tau2_max, tau2_max]; held constant over a step)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="alpha1" valueReference="19" causality="output" variability="continuous" initial="calculated"
                    description="Angle of link 1, in [-pi, pi) after every step">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="alpha1_dot" valueReference="20" causality="output" variability="continuous" initial="calculated"
                    description="Angular velocity of joint 1, in [-omega_max, omega_max] after every step">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="alpha2" valueReference="21" causality="output" variability="continuous" initial="calculated"
                    description="Angle of link 2 relative to link 1, in [-pi, pi) after every step">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="alpha2_dot" valueReference="22" causality="output" variability="continuous" initial="calculated"
                    description="Angular velocity of joint 2, in [-omega_max, omega_max] after every step">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="sample_period" valueReference="23" causality="parameter" variability="fixed" initial="exact"
                    description="Period of the time events at which the angles are wrapped and the velocities clipped (0: never)">
      <Real start="0.05" min="0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="der(alpha1)" valueReference="24" causality="local" variability="continuous"
                    description="Time derivative of alpha1">
      <Real derivative="20"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="der(alpha1_dot)" valueReference="25" causality="local" variability="continuous"
                    description="Time derivative of alpha1_dot">
      <Real derivative="21"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="der(alpha2)" valueReference="26" causality="local" variability="continuous"
                    description="Time derivative of alpha2">
      <Real derivative="22"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="der(alpha2_dot)" valueReference="27" causality="local" variability="continuous"
                    description="Time derivative of alpha2_dot">
      <Real derivative="23"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="20" dependencies="20"/>
      <Unknown index="21" dependencies="21"/>
      <Unknown index="22" dependencies="22"/>
      <Unknown index="23" dependencies="23"/>
    </Outputs>
    <Derivatives>
      <Unknown index="25" dependencies="21"/>
      <Unknown index="26" dependencies="18 19 21 22 23"/>
      <Unknown index="27" dependencies="23"/>
      <Unknown index="28" dependencies="18 19 21 22 23"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="20" dependencies="14"/>
      <Unknown index="21" dependencies="15"/>
      <Unknown index="22" dependencies="16"/>
      <Unknown index="23" dependencies="17"/>
      <Unknown index="25" dependencies="15"/>
      <Unknown index="26" dependencies="14 15 16 17 18 19"/>
      <Unknown index="27" dependencies="17"/>
      <Unknown index="28" dependencies="14 15 16 17 18 19"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
