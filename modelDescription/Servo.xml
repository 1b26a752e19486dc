<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Servo" guid="{78fbede4-a13b-0000-0c62-0396a176ef18}" description="The chapter's PD servo: tau_A = clamp(K_P (theta_ref - theta) - K_D omega, +-tau_max), theta_ref = theta_center - amplitude sin(2 pi frequency t)" author="lamfin" version="0.1.0" generationTool="lamfin fmu-build" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Servo" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="Servo" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialisation, mode changes, events and steps"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error or fmi2Discard (on by default)"/>
    <Category name="logAll" description="Everything, including a line for every fmi2 call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="K_P" valueReference="0" description="Proportional gain" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" min="0" start="30"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="K_D" valueReference="1" description="Derivative gain on the fin rate" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" min="0" start="0.1"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="amplitude" valueReference="2" description="Amplitude of the reference" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.17453292519943295"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="frequency" valueReference="3" description="Frequency of the reference" causality="parameter" variability="tunable" initial="exact">
      <Real unit="Hz" min="0" start="2"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="theta_center" valueReference="4" description="Centre of the reference" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" start="1.5707963267948966"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="tau_max" valueReference="5" description="Torque limit: the command is clamped to +-tau_max" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m" min="0" start="0.0588"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="theta" valueReference="6" description="Fin angle, counter-clockwise from +x" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="1.5707963267948966"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="omega" valueReference="7" description="Fin angular rate" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="tau_A" valueReference="8" description="Torque command for the fin's actuator" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="theta_ref" valueReference="9" description="Reference fin angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="9" dependencies="7 8"/>
      <Unknown index="10" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9"/>
      <Unknown index="10"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
