<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Servo" guid="{152df9f8-9037-0000-60eb-397b8d2790a6}" description="The chapter's PD servo: tau_A = clamp(K_P (theta_ref - theta) - K_D omega, +-tau_max), theta_ref = theta_center - amplitude sin(2 pi frequency t) (or a squarer gait, or the input theta_ref_in)" author="lamfin" version="0.1.0" generationTool="lamfin fmu-build" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Servo" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="Servo" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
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
  <TypeDefinitions>
    <SimpleType name="ReferenceSource">
      <Enumeration>
        <Item name="gait" value="1" description="the built-in gait: theta_center - amplitude * shape(2 pi frequency t)"/>
        <Item name="input" value="2" description="the input theta_ref_in"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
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
    <ScalarVariable name="squareness" valueReference="6" description="Shape of the built-in gait: 0 is the chapter's sine, s &gt; 0 is tanh(s sin(2 pi frequency t)) / tanh(s), of the same amplitude and period, flatter at the turns (a square wave as s grows)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" max="50" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="reference" valueReference="7" description="Source of the reference: the built-in gait (1) or the input theta_ref_in (2)" causality="parameter" variability="tunable" initial="exact">
      <Enumeration declaredType="ReferenceSource" start="1"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="theta" valueReference="8" description="Fin angle, counter-clockwise from +x" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="1.5707963267948966"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="omega" valueReference="9" description="Fin angular rate" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="theta_ref_in" valueReference="10" description="Reference fin angle from outside, followed when reference = input (2)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="1.5707963267948966"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="tau_A" valueReference="11" description="Torque command for the fin's actuator" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="theta_ref" valueReference="12" description="Reference fin angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="12" dependencies="9 10 11"/>
      <Unknown index="13" dependencies="11"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="12"/>
      <Unknown index="13"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
