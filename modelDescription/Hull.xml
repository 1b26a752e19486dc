<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Hull" guid="{75a08643-2355-0000-56ef-89157ea716fc}" description="A hull in surge: M dU/dt = thrust - 1/2 rho_w C_hull A_hull U |U|, d distance/dt = U" author="lamfin" version="0.1.0" generationTool="lamfin fmu-build" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Hull" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="Hull" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialisation, mode changes, events and steps"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error or fmi2Discard (on by default)"/>
    <Category name="logAll" description="Everything, including a line for every fmi2 call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="30" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="M" valueReference="0" description="Mass of the body plus its added mass in surge" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" min="0" start="0.4"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="C_hull" valueReference="1" description="Drag coefficient of the hull (on its frontal area)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" start="0.3"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="A_hull" valueReference="2" description="Frontal area of the hull" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m2" min="0" start="0.004"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="rho_w" valueReference="3" description="Density of the water" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m3" min="0" start="1000"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="U_start" valueReference="4" description="Swimming speed at the start" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="thrust" valueReference="5" description="Thrust on the body along its direction of swimming" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="swim_speed" valueReference="6" description="Swimming speed U; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="distance" valueReference="7" description="Distance swum; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="hull_drag" valueReference="8" description="Drag of the water on the hull, 1/2 rho_w C_hull A_hull U |U|" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="der(swim_speed)" valueReference="9" description="Time derivative of swim_speed" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="7"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="der(distance)" valueReference="10" description="Time derivative of distance" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="8"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies="7"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="7"/>
    </Outputs>
    <Derivatives>
      <Unknown index="10" dependencies="6 7"/>
      <Unknown index="11" dependencies="7"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
