<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Hull" instantiationToken="{75a08643-2355-0000-56ef-89157ea716fc}" description="A hull in surge: M dU/dt = thrust - 1/2 rho_w C_hull A_hull U |U|, d distance/dt = U" author="lamfin" version="0.1.0" generationTool="lamfin fmu-build" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="Hull" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" providesEvaluateDiscreteStates="false" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="Hull" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" providesEvaluateDiscreteStates="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Dimensionless" quantity="Dimensionless" unit="1"/>
    <Float64Type name="Force" quantity="Force" unit="N"/>
    <Float64Type name="Mass" quantity="Mass" unit="kg"/>
    <Float64Type name="Density" quantity="Density" unit="kg/m3"/>
    <Float64Type name="Length" quantity="Length" unit="m"/>
    <Float64Type name="Velocity" quantity="Velocity" unit="m/s"/>
    <Float64Type name="Acceleration" quantity="Acceleration" unit="m/s2"/>
    <Float64Type name="Area" quantity="Area" unit="m2"/>
    <Float64Type name="Time" quantity="Time" unit="s"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialisation, mode changes, events and steps"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi3Warning"/>
    <Category name="logStatusError" description="Messages of calls that return fmi3Error or fmi3Discard (on by default)"/>
    <Category name="logAll" description="Everything, including a line for every fmi3 call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="30" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1073741824" description="Simulation time" causality="independent" variability="continuous" declaredType="Time"/>
    <Float64 name="M" valueReference="0" description="Mass of the body plus its added mass in surge" causality="parameter" variability="tunable" initial="exact" declaredType="Mass" min="0" start="0.4"/>
    <Float64 name="C_hull" valueReference="1" description="Drag coefficient of the hull (on its frontal area)" causality="parameter" variability="tunable" initial="exact" declaredType="Dimensionless" min="0" start="0.3"/>
    <Float64 name="A_hull" valueReference="2" description="Frontal area of the hull" causality="parameter" variability="tunable" initial="exact" declaredType="Area" min="0" start="0.004"/>
    <Float64 name="rho_w" valueReference="3" description="Density of the water" causality="parameter" variability="tunable" initial="exact" declaredType="Density" min="0" start="1000"/>
    <Float64 name="U_start" valueReference="4" description="Swimming speed at the start" causality="parameter" variability="fixed" initial="exact" declaredType="Velocity" start="0"/>
    <Float64 name="thrust" valueReference="5" description="Thrust on the body along its direction of swimming" causality="input" variability="continuous" declaredType="Force" start="0"/>
    <Float64 name="swim_speed" valueReference="6" description="Swimming speed U; a state" causality="output" variability="continuous" initial="calculated" declaredType="Velocity"/>
    <Float64 name="distance" valueReference="7" description="Distance swum; a state" causality="output" variability="continuous" initial="calculated" declaredType="Length"/>
    <Float64 name="hull_drag" valueReference="8" description="Drag of the water on the hull, 1/2 rho_w C_hull A_hull U |U|" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="der(swim_speed)" valueReference="9" description="Time derivative of swim_speed" causality="local" variability="continuous" initial="calculated" declaredType="Acceleration" derivative="6"/>
    <Float64 name="der(distance)" valueReference="10" description="Time derivative of distance" causality="local" variability="continuous" initial="calculated" declaredType="Velocity" derivative="7"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="6" dependencies="6"/>
    <Output valueReference="7" dependencies="7"/>
    <Output valueReference="8" dependencies="0 1 2 3 4 6"/>
    <ContinuousStateDerivative valueReference="9" dependencies="0 1 2 3 4 5 6"/>
    <ContinuousStateDerivative valueReference="10" dependencies="0 1 2 3 4 6"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
  </ModelStructure>
</fmiModelDescription>
