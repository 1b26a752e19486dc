<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Servo" instantiationToken="{152df9f8-9037-0000-60eb-397b8d2790a6}" description="The chapter's PD servo: tau_A = clamp(K_P (theta_ref - theta) - K_D omega, +-tau_max), theta_ref = theta_center - amplitude sin(2 pi frequency t) (or a squarer gait, or the input theta_ref_in)" author="lamfin" version="0.1.0" generationTool="lamfin fmu-build" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="Servo" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" providesEvaluateDiscreteStates="false" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="Servo" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" providesEvaluateDiscreteStates="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false"/>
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
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Dimensionless" quantity="Dimensionless" unit="1"/>
    <Float64Type name="Frequency" quantity="Frequency" unit="Hz"/>
    <Float64Type name="Torque" quantity="Torque" unit="N.m"/>
    <Float64Type name="RotationalDampingConstant" quantity="RotationalDampingConstant" unit="N.m.s/rad"/>
    <Float64Type name="RotationalSpringConstant" quantity="RotationalSpringConstant" unit="N.m/rad"/>
    <Float64Type name="Angle" quantity="Angle" unit="rad" displayUnit="deg"/>
    <Float64Type name="AngularVelocity" quantity="AngularVelocity" unit="rad/s"/>
    <Float64Type name="Time" quantity="Time" unit="s"/>
    <EnumerationType name="ReferenceSource">
      <Item name="gait" value="1" description="the built-in gait: theta_center - amplitude * shape(2 pi frequency t)"/>
      <Item name="input" value="2" description="the input theta_ref_in"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialisation, mode changes, events and steps"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi3Warning"/>
    <Category name="logStatusError" description="Messages of calls that return fmi3Error or fmi3Discard (on by default)"/>
    <Category name="logAll" description="Everything, including a line for every fmi3 call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1073741824" description="Simulation time" causality="independent" variability="continuous" declaredType="Time"/>
    <Float64 name="K_P" valueReference="0" description="Proportional gain" causality="parameter" variability="tunable" initial="exact" declaredType="RotationalSpringConstant" min="0" start="30"/>
    <Float64 name="K_D" valueReference="1" description="Derivative gain on the fin rate" causality="parameter" variability="tunable" initial="exact" declaredType="RotationalDampingConstant" min="0" start="0.1"/>
    <Float64 name="amplitude" valueReference="2" description="Amplitude of the reference" causality="parameter" variability="tunable" initial="exact" declaredType="Angle" start="0.17453292519943295"/>
    <Float64 name="frequency" valueReference="3" description="Frequency of the reference" causality="parameter" variability="tunable" initial="exact" declaredType="Frequency" min="0" start="2"/>
    <Float64 name="theta_center" valueReference="4" description="Centre of the reference" causality="parameter" variability="tunable" initial="exact" declaredType="Angle" start="1.5707963267948966"/>
    <Float64 name="tau_max" valueReference="5" description="Torque limit: the command is clamped to +-tau_max" causality="parameter" variability="tunable" initial="exact" declaredType="Torque" min="0" start="0.0588"/>
    <Float64 name="squareness" valueReference="6" description="Shape of the built-in gait: 0 is the chapter's sine, s &gt; 0 is tanh(s sin(2 pi frequency t)) / tanh(s), of the same amplitude and period, flatter at the turns (a square wave as s grows)" causality="parameter" variability="tunable" initial="exact" declaredType="Dimensionless" min="0" max="50" start="0"/>
    <Enumeration name="reference" valueReference="7" description="Source of the reference: the built-in gait (1) or the input theta_ref_in (2)" causality="parameter" variability="tunable" initial="exact" declaredType="ReferenceSource" start="1"/>
    <Float64 name="theta" valueReference="8" description="Fin angle, counter-clockwise from +x" causality="input" variability="continuous" declaredType="Angle" start="1.5707963267948966"/>
    <Float64 name="omega" valueReference="9" description="Fin angular rate" causality="input" variability="continuous" declaredType="AngularVelocity" start="0"/>
    <Float64 name="theta_ref_in" valueReference="10" description="Reference fin angle from outside, followed when reference = input (2)" causality="input" variability="continuous" declaredType="Angle" start="1.5707963267948966"/>
    <Float64 name="tau_A" valueReference="11" description="Torque command for the fin's actuator" causality="output" variability="continuous" initial="calculated" declaredType="Torque"/>
    <Float64 name="theta_ref" valueReference="12" description="Reference fin angle" causality="output" variability="continuous" initial="calculated" declaredType="Angle"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="11" dependencies="0 1 2 3 4 5 6 7 8 9 10 1073741824"/>
    <Output valueReference="12" dependencies="0 1 2 3 4 5 6 7 10 1073741824"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
  </ModelStructure>
</fmiModelDescription>
