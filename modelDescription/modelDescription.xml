<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="LaminatedFin" guid="{00a62492-29ec-0001-f418-c9cec5e85e25}" description="Laminated fin robot: a rigid fin on a motor joint inside a closed loop of 40 massless film links (refinement m = 1), penalty contact, one-sided drag, enclosed-fluid inertia and (k_A &gt; 0) the outer water's reactive force" author="lamfin" version="0.1.0" generationTool="lamfin fmu-build" variableNamingConvention="structured" numberOfEventIndicators="41">
  <ModelExchange modelIdentifier="LaminatedFin" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="LaminatedFin" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m2">
      <BaseUnit kg="1" m="3" s="-2"/>
      <DisplayUnit name="gf.cm2" factor="1019716.2129779281"/>
    </Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="IntegratorKind">
      <Enumeration>
        <Item name="rk_gill" value="1" description="Runge-Kutta-Gill, fixed step dt_internal (the chapter's method)"/>
        <Item name="rk4" value="2" description="Classical fourth-order Runge-Kutta, fixed step dt_internal"/>
        <Item name="dopri5" value="3" description="Dormand-Prince 5(4), adaptive (rtol, atol), steps of at most dt_internal"/>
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
    <ScalarVariable name="inertia_fin" valueReference="0" description="Moment of inertia of the rigid fin about its pivot, I_R" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" min="0" start="0.0004033"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="fin_length" valueReference="1" description="Length of the fin plate from the pivot to the start of its round tip cap, L_fin" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" min="0" max="0.09797858921465329" start="0.08"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="fin_half_thickness" valueReference="2" description="Half-thickness of the fin plate, h (also the tip cap's radius)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" min="0" max="0.01" start="0.001"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="base_half_width" valueReference="3" description="Half the distance between the film's fixed base joints, a: R1 at (+a, 0), L1 at (-a, 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.01"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="link_length" valueReference="4" description="Length of one film link of the chapter's film (refinement m divides it), l" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.005"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="depth" valueReference="5" description="Depth of fin and film out of the plane, d" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" min="0" start="0.1"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="EI" valueReference="6" description="Flexural rigidity of the film, EI; joint stiffness k = 2 EI / l (3.14 gf cm^2)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m2" displayUnit="gf.cm2" min="0" start="3.0792881000000003e-6"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="joint_damping" valueReference="7" description="Damping of one film joint of the chapter's 5 mm link, b" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" min="0" start="0.004"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="contact_stiffness" valueReference="8" description="Penalty stiffness of one fin-joint contact of the chapter's film, K_p" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/m" min="0" start="300"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="contact_damping" valueReference="9" description="Penalty damping of one fin-joint contact of the chapter's film, B_p" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.s/m" min="0" start="0.1"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="fluid_density" valueReference="10" description="Density of the enclosed insulating fluid (Fluorinert FC-3283), rho" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m3" min="0" start="1830"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="water_density" valueReference="11" description="Density of the surrounding water, rho_w" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m3" min="0" start="1000"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="drag_coefficient" valueReference="12" description="Drag coefficient of a film link moving outward, C_d" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" start="1.3"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="tau_max" valueReference="13" description="Actuator torque limit: the applied torque is the input clamped to +-tau_max" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m" min="0" start="0.0588"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="rest_r1" valueReference="14" description="Rest angle of joint R1 (Eq. 18), also its initial angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-3.141592653589793" max="3.141592653589793" start="1.6207548058369075"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="rest_r17" valueReference="15" description="Rest angle of joint R17, the right bend at the fin's tip height (Eq. 18)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-3.141592653589793" max="3.141592653589793" start="0.2547342949870764"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="rest_r21" valueReference="16" description="Rest angle of joint R21, the apex (Eq. 18)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-3.141592653589793" max="3.141592653589793" start="2.532207454597469"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="rest_l1" valueReference="17" description="Rest angle of joint L1 (Eq. 18)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-3.141592653589793" max="3.141592653589793" start="1.520838022285811"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="rest_l17" valueReference="18" description="Rest angle of joint L17, the left bend at the fin's tip height (Eq. 18)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-3.141592653589793" max="3.141592653589793" start="-0.2547342949870764"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="theta_start" valueReference="19" description="Initial fin angle, counter-clockwise from +x (pi/2: along +y, at rest)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="0" max="3.141592653589793" start="1.5707963267948966"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="omega_start" valueReference="20" description="Initial fin angular rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="closure_gain" valueReference="21" description="Baumgarte gain holding the loop closure: the residual decays as exp(-beta t)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" min="0" start="20"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="dt_internal" valueReference="22" description="Largest internal integration step (the fixed step of RK-Gill and RK4) (Co-Simulation only)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" min="0" start="0.001"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="rtol" valueReference="23" description="Relative tolerance of the adaptive integrator (Co-Simulation only)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" max="1" start="1e-6"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="atol" valueReference="24" description="Absolute tolerance of the adaptive integrator (on angles and rates) (Co-Simulation only)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" start="1e-9"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="integrator" valueReference="25" description="Integrator of the Co-Simulation interface (unused in Model Exchange)" causality="parameter" variability="tunable" initial="exact">
      <Enumeration declaredType="IntegratorKind" start="1"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="tau_A" valueReference="26" description="Actuator torque asked for; the plant applies it clamped to +-tau_max" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="swim_speed" valueReference="27" description="Swimming speed U of the body toward -y: the water streams past the film at (0, U) (0: still water; negative: backing up)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="theta" valueReference="28" description="Fin angle, counter-clockwise from +x (pi/2 at rest); a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="omega" valueReference="29" description="Fin angular rate; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="tau_applied" valueReference="30" description="Actuator torque applied (tau_A clamped to +-tau_max)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="tau_p" valueReference="31" description="Torque of the film's contact forces on the fin about the pivot" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="I_F" valueReference="32" description="Inertia of the fluid enclosed by the film, carried by the fin" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="F_contact_x" valueReference="33" description="Total contact force on the fin, x component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="F_contact_y" valueReference="34" description="Total contact force on the fin, y component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="f_contact[1]" valueReference="35" description="Magnitude of the contact force on film joint R1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="f_contact[2]" valueReference="36" description="Magnitude of the contact force on film joint R2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="f_contact[3]" valueReference="37" description="Magnitude of the contact force on film joint R3" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="f_contact[4]" valueReference="38" description="Magnitude of the contact force on film joint R4" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="f_contact[5]" valueReference="39" description="Magnitude of the contact force on film joint R5" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="f_contact[6]" valueReference="40" description="Magnitude of the contact force on film joint R6" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="f_contact[7]" valueReference="41" description="Magnitude of the contact force on film joint R7" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="f_contact[8]" valueReference="42" description="Magnitude of the contact force on film joint R8" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="f_contact[9]" valueReference="43" description="Magnitude of the contact force on film joint R9" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="f_contact[10]" valueReference="44" description="Magnitude of the contact force on film joint R10" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="f_contact[11]" valueReference="45" description="Magnitude of the contact force on film joint R11" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="f_contact[12]" valueReference="46" description="Magnitude of the contact force on film joint R12" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="f_contact[13]" valueReference="47" description="Magnitude of the contact force on film joint R13" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="f_contact[14]" valueReference="48" description="Magnitude of the contact force on film joint R14" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="f_contact[15]" valueReference="49" description="Magnitude of the contact force on film joint R15" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="f_contact[16]" valueReference="50" description="Magnitude of the contact force on film joint R16" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="f_contact[17]" valueReference="51" description="Magnitude of the contact force on film joint R17" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="f_contact[18]" valueReference="52" description="Magnitude of the contact force on film joint R18" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="f_contact[19]" valueReference="53" description="Magnitude of the contact force on film joint R19" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="f_contact[20]" valueReference="54" description="Magnitude of the contact force on film joint R20" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="f_contact[21]" valueReference="55" description="Magnitude of the contact force on film joint R21" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="f_contact[22]" valueReference="56" description="Magnitude of the contact force on film joint L1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="f_contact[23]" valueReference="57" description="Magnitude of the contact force on film joint L2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="f_contact[24]" valueReference="58" description="Magnitude of the contact force on film joint L3" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="f_contact[25]" valueReference="59" description="Magnitude of the contact force on film joint L4" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="f_contact[26]" valueReference="60" description="Magnitude of the contact force on film joint L5" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="f_contact[27]" valueReference="61" description="Magnitude of the contact force on film joint L6" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="f_contact[28]" valueReference="62" description="Magnitude of the contact force on film joint L7" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="f_contact[29]" valueReference="63" description="Magnitude of the contact force on film joint L8" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="f_contact[30]" valueReference="64" description="Magnitude of the contact force on film joint L9" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="f_contact[31]" valueReference="65" description="Magnitude of the contact force on film joint L10" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="f_contact[32]" valueReference="66" description="Magnitude of the contact force on film joint L11" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="f_contact[33]" valueReference="67" description="Magnitude of the contact force on film joint L12" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="f_contact[34]" valueReference="68" description="Magnitude of the contact force on film joint L13" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="f_contact[35]" valueReference="69" description="Magnitude of the contact force on film joint L14" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="f_contact[36]" valueReference="70" description="Magnitude of the contact force on film joint L15" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="f_contact[37]" valueReference="71" description="Magnitude of the contact force on film joint L16" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="f_contact[38]" valueReference="72" description="Magnitude of the contact force on film joint L17" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="f_contact[39]" valueReference="73" description="Magnitude of the contact force on film joint L18" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="f_contact[40]" valueReference="74" description="Magnitude of the contact force on film joint L19" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="f_contact[41]" valueReference="75" description="Magnitude of the contact force on film joint L20" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="x_joint[1]" valueReference="76" description="x of film joint R1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="x_joint[2]" valueReference="77" description="x of film joint R2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="x_joint[3]" valueReference="78" description="x of film joint R3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="x_joint[4]" valueReference="79" description="x of film joint R4" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="x_joint[5]" valueReference="80" description="x of film joint R5" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="x_joint[6]" valueReference="81" description="x of film joint R6" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="x_joint[7]" valueReference="82" description="x of film joint R7" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="x_joint[8]" valueReference="83" description="x of film joint R8" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="x_joint[9]" valueReference="84" description="x of film joint R9" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="x_joint[10]" valueReference="85" description="x of film joint R10" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="x_joint[11]" valueReference="86" description="x of film joint R11" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="x_joint[12]" valueReference="87" description="x of film joint R12" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="x_joint[13]" valueReference="88" description="x of film joint R13" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="x_joint[14]" valueReference="89" description="x of film joint R14" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="x_joint[15]" valueReference="90" description="x of film joint R15" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="x_joint[16]" valueReference="91" description="x of film joint R16" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="x_joint[17]" valueReference="92" description="x of film joint R17" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="x_joint[18]" valueReference="93" description="x of film joint R18" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="x_joint[19]" valueReference="94" description="x of film joint R19" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="x_joint[20]" valueReference="95" description="x of film joint R20" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="x_joint[21]" valueReference="96" description="x of film joint R21" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="x_joint[22]" valueReference="97" description="x of film joint L1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="x_joint[23]" valueReference="98" description="x of film joint L2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="x_joint[24]" valueReference="99" description="x of film joint L3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="x_joint[25]" valueReference="100" description="x of film joint L4" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="x_joint[26]" valueReference="101" description="x of film joint L5" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="x_joint[27]" valueReference="102" description="x of film joint L6" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="x_joint[28]" valueReference="103" description="x of film joint L7" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="x_joint[29]" valueReference="104" description="x of film joint L8" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="x_joint[30]" valueReference="105" description="x of film joint L9" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="x_joint[31]" valueReference="106" description="x of film joint L10" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="x_joint[32]" valueReference="107" description="x of film joint L11" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="x_joint[33]" valueReference="108" description="x of film joint L12" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 110 -->
    <ScalarVariable name="x_joint[34]" valueReference="109" description="x of film joint L13" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 111 -->
    <ScalarVariable name="x_joint[35]" valueReference="110" description="x of film joint L14" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 112 -->
    <ScalarVariable name="x_joint[36]" valueReference="111" description="x of film joint L15" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 113 -->
    <ScalarVariable name="x_joint[37]" valueReference="112" description="x of film joint L16" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 114 -->
    <ScalarVariable name="x_joint[38]" valueReference="113" description="x of film joint L17" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 115 -->
    <ScalarVariable name="x_joint[39]" valueReference="114" description="x of film joint L18" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 116 -->
    <ScalarVariable name="x_joint[40]" valueReference="115" description="x of film joint L19" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 117 -->
    <ScalarVariable name="x_joint[41]" valueReference="116" description="x of film joint L20" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 118 -->
    <ScalarVariable name="y_joint[1]" valueReference="117" description="y of film joint R1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 119 -->
    <ScalarVariable name="y_joint[2]" valueReference="118" description="y of film joint R2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 120 -->
    <ScalarVariable name="y_joint[3]" valueReference="119" description="y of film joint R3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 121 -->
    <ScalarVariable name="y_joint[4]" valueReference="120" description="y of film joint R4" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 122 -->
    <ScalarVariable name="y_joint[5]" valueReference="121" description="y of film joint R5" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 123 -->
    <ScalarVariable name="y_joint[6]" valueReference="122" description="y of film joint R6" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 124 -->
    <ScalarVariable name="y_joint[7]" valueReference="123" description="y of film joint R7" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 125 -->
    <ScalarVariable name="y_joint[8]" valueReference="124" description="y of film joint R8" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 126 -->
    <ScalarVariable name="y_joint[9]" valueReference="125" description="y of film joint R9" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 127 -->
    <ScalarVariable name="y_joint[10]" valueReference="126" description="y of film joint R10" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 128 -->
    <ScalarVariable name="y_joint[11]" valueReference="127" description="y of film joint R11" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 129 -->
    <ScalarVariable name="y_joint[12]" valueReference="128" description="y of film joint R12" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 130 -->
    <ScalarVariable name="y_joint[13]" valueReference="129" description="y of film joint R13" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 131 -->
    <ScalarVariable name="y_joint[14]" valueReference="130" description="y of film joint R14" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 132 -->
    <ScalarVariable name="y_joint[15]" valueReference="131" description="y of film joint R15" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 133 -->
    <ScalarVariable name="y_joint[16]" valueReference="132" description="y of film joint R16" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 134 -->
    <ScalarVariable name="y_joint[17]" valueReference="133" description="y of film joint R17" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 135 -->
    <ScalarVariable name="y_joint[18]" valueReference="134" description="y of film joint R18" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 136 -->
    <ScalarVariable name="y_joint[19]" valueReference="135" description="y of film joint R19" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 137 -->
    <ScalarVariable name="y_joint[20]" valueReference="136" description="y of film joint R20" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 138 -->
    <ScalarVariable name="y_joint[21]" valueReference="137" description="y of film joint R21" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 139 -->
    <ScalarVariable name="y_joint[22]" valueReference="138" description="y of film joint L1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 140 -->
    <ScalarVariable name="y_joint[23]" valueReference="139" description="y of film joint L2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 141 -->
    <ScalarVariable name="y_joint[24]" valueReference="140" description="y of film joint L3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 142 -->
    <ScalarVariable name="y_joint[25]" valueReference="141" description="y of film joint L4" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 143 -->
    <ScalarVariable name="y_joint[26]" valueReference="142" description="y of film joint L5" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 144 -->
    <ScalarVariable name="y_joint[27]" valueReference="143" description="y of film joint L6" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 145 -->
    <ScalarVariable name="y_joint[28]" valueReference="144" description="y of film joint L7" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 146 -->
    <ScalarVariable name="y_joint[29]" valueReference="145" description="y of film joint L8" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 147 -->
    <ScalarVariable name="y_joint[30]" valueReference="146" description="y of film joint L9" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 148 -->
    <ScalarVariable name="y_joint[31]" valueReference="147" description="y of film joint L10" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 149 -->
    <ScalarVariable name="y_joint[32]" valueReference="148" description="y of film joint L11" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 150 -->
    <ScalarVariable name="y_joint[33]" valueReference="149" description="y of film joint L12" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 151 -->
    <ScalarVariable name="y_joint[34]" valueReference="150" description="y of film joint L13" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 152 -->
    <ScalarVariable name="y_joint[35]" valueReference="151" description="y of film joint L14" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 153 -->
    <ScalarVariable name="y_joint[36]" valueReference="152" description="y of film joint L15" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 154 -->
    <ScalarVariable name="y_joint[37]" valueReference="153" description="y of film joint L16" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 155 -->
    <ScalarVariable name="y_joint[38]" valueReference="154" description="y of film joint L17" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 156 -->
    <ScalarVariable name="y_joint[39]" valueReference="155" description="y of film joint L18" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 157 -->
    <ScalarVariable name="y_joint[40]" valueReference="156" description="y of film joint L19" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 158 -->
    <ScalarVariable name="y_joint[41]" valueReference="157" description="y of film joint L20" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 159 -->
    <ScalarVariable name="P_actuator" valueReference="158" description="Actuator power tau_applied * omega" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 160 -->
    <ScalarVariable name="P_joint_damping" valueReference="159" description="Power dissipated by film joint damping" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 161 -->
    <ScalarVariable name="P_contact_damping" valueReference="160" description="Power dissipated by contact damping" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 162 -->
    <ScalarVariable name="P_drag" valueReference="161" description="Power dissipated by hydrodynamic drag on the film" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 163 -->
    <ScalarVariable name="P_inertia_change" valueReference="162" description="1/2 dI_F/dt omega^2, left unbalanced by the chapter's fin equation" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 164 -->
    <ScalarVariable name="P_closure" valueReference="163" description="Work rate of the Baumgarte loop-closure correction" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 165 -->
    <ScalarVariable name="P_stored_rate" valueReference="164" description="Rate of change of stored energy (kinetic + elastic, + the outer water's kinetic energy E_A)" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 166 -->
    <ScalarVariable name="P_thrust" valueReference="165" description="Useful power delivered to the swimming body, swim_speed * thrust" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 167 -->
    <ScalarVariable name="closure_residual" valueReference="166" description="Film loop closure residual (as a length)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 168 -->
    <ScalarVariable name="F_hydro_x" valueReference="167" description="Force of the water on the film, summed over the links, x component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 169 -->
    <ScalarVariable name="F_hydro_y" valueReference="168" description="Force of the water on the film, summed over the links, y component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 170 -->
    <ScalarVariable name="F_pivot_x" valueReference="169" description="Force of the fin on the body at the pivot, x component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 171 -->
    <ScalarVariable name="F_pivot_y" valueReference="170" description="Force of the fin on the body at the pivot, y component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 172 -->
    <ScalarVariable name="F_base_R_x" valueReference="171" description="Force of the film on the body at base joint R1, x component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 173 -->
    <ScalarVariable name="F_base_R_y" valueReference="172" description="Force of the film on the body at base joint R1, y component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 174 -->
    <ScalarVariable name="F_base_L_x" valueReference="173" description="Force of the film on the body at base joint L1, x component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 175 -->
    <ScalarVariable name="F_base_L_y" valueReference="174" description="Force of the film on the body at base joint L1, y component" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 176 -->
    <ScalarVariable name="thrust" valueReference="175" description="Thrust on the body along its swimming direction (-y): thrust_drag + thrust_reactive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 177 -->
    <ScalarVariable name="q[1]" valueReference="176" description="Relative angle of film joint R1 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 178 -->
    <ScalarVariable name="q[2]" valueReference="177" description="Relative angle of film joint R2 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 179 -->
    <ScalarVariable name="q[3]" valueReference="178" description="Relative angle of film joint R3 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 180 -->
    <ScalarVariable name="q[4]" valueReference="179" description="Relative angle of film joint R4 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 181 -->
    <ScalarVariable name="q[5]" valueReference="180" description="Relative angle of film joint R5 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 182 -->
    <ScalarVariable name="q[6]" valueReference="181" description="Relative angle of film joint R6 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 183 -->
    <ScalarVariable name="q[7]" valueReference="182" description="Relative angle of film joint R7 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 184 -->
    <ScalarVariable name="q[8]" valueReference="183" description="Relative angle of film joint R8 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 185 -->
    <ScalarVariable name="q[9]" valueReference="184" description="Relative angle of film joint R9 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 186 -->
    <ScalarVariable name="q[10]" valueReference="185" description="Relative angle of film joint R10 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 187 -->
    <ScalarVariable name="q[11]" valueReference="186" description="Relative angle of film joint R11 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 188 -->
    <ScalarVariable name="q[12]" valueReference="187" description="Relative angle of film joint R12 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 189 -->
    <ScalarVariable name="q[13]" valueReference="188" description="Relative angle of film joint R13 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 190 -->
    <ScalarVariable name="q[14]" valueReference="189" description="Relative angle of film joint R14 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 191 -->
    <ScalarVariable name="q[15]" valueReference="190" description="Relative angle of film joint R15 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 192 -->
    <ScalarVariable name="q[16]" valueReference="191" description="Relative angle of film joint R16 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 193 -->
    <ScalarVariable name="q[17]" valueReference="192" description="Relative angle of film joint R17 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 194 -->
    <ScalarVariable name="q[18]" valueReference="193" description="Relative angle of film joint R18 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 195 -->
    <ScalarVariable name="q[19]" valueReference="194" description="Relative angle of film joint R19 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 196 -->
    <ScalarVariable name="q[20]" valueReference="195" description="Relative angle of film joint R20 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 197 -->
    <ScalarVariable name="q[21]" valueReference="196" description="Relative angle of film joint R21 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 198 -->
    <ScalarVariable name="q[22]" valueReference="197" description="Relative angle of film joint L1 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 199 -->
    <ScalarVariable name="q[23]" valueReference="198" description="Relative angle of film joint L2 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 200 -->
    <ScalarVariable name="q[24]" valueReference="199" description="Relative angle of film joint L3 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 201 -->
    <ScalarVariable name="q[25]" valueReference="200" description="Relative angle of film joint L4 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 202 -->
    <ScalarVariable name="q[26]" valueReference="201" description="Relative angle of film joint L5 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 203 -->
    <ScalarVariable name="q[27]" valueReference="202" description="Relative angle of film joint L6 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 204 -->
    <ScalarVariable name="q[28]" valueReference="203" description="Relative angle of film joint L7 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 205 -->
    <ScalarVariable name="q[29]" valueReference="204" description="Relative angle of film joint L8 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 206 -->
    <ScalarVariable name="q[30]" valueReference="205" description="Relative angle of film joint L9 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 207 -->
    <ScalarVariable name="q[31]" valueReference="206" description="Relative angle of film joint L10 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 208 -->
    <ScalarVariable name="q[32]" valueReference="207" description="Relative angle of film joint L11 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 209 -->
    <ScalarVariable name="q[33]" valueReference="208" description="Relative angle of film joint L12 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 210 -->
    <ScalarVariable name="q[34]" valueReference="209" description="Relative angle of film joint L13 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 211 -->
    <ScalarVariable name="q[35]" valueReference="210" description="Relative angle of film joint L14 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 212 -->
    <ScalarVariable name="q[36]" valueReference="211" description="Relative angle of film joint L15 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 213 -->
    <ScalarVariable name="q[37]" valueReference="212" description="Relative angle of film joint L16 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 214 -->
    <ScalarVariable name="q[38]" valueReference="213" description="Relative angle of film joint L17 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 215 -->
    <ScalarVariable name="q[39]" valueReference="214" description="Relative angle of film joint L18 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 216 -->
    <ScalarVariable name="q[40]" valueReference="215" description="Relative angle of film joint L19 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 217 -->
    <ScalarVariable name="q[41]" valueReference="216" description="Relative angle of film joint L20 (a state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 218 -->
    <ScalarVariable name="der(theta)" valueReference="217" description="Time derivative of theta" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="29"/>
    </ScalarVariable>
    <!-- index 219 -->
    <ScalarVariable name="der(omega)" valueReference="218" description="Time derivative of omega" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="30"/>
    </ScalarVariable>
    <!-- index 220 -->
    <ScalarVariable name="der(q[1])" valueReference="219" description="Time derivative of q[1]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="177"/>
    </ScalarVariable>
    <!-- index 221 -->
    <ScalarVariable name="der(q[2])" valueReference="220" description="Time derivative of q[2]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="178"/>
    </ScalarVariable>
    <!-- index 222 -->
    <ScalarVariable name="der(q[3])" valueReference="221" description="Time derivative of q[3]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="179"/>
    </ScalarVariable>
    <!-- index 223 -->
    <ScalarVariable name="der(q[4])" valueReference="222" description="Time derivative of q[4]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="180"/>
    </ScalarVariable>
    <!-- index 224 -->
    <ScalarVariable name="der(q[5])" valueReference="223" description="Time derivative of q[5]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="181"/>
    </ScalarVariable>
    <!-- index 225 -->
    <ScalarVariable name="der(q[6])" valueReference="224" description="Time derivative of q[6]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="182"/>
    </ScalarVariable>
    <!-- index 226 -->
    <ScalarVariable name="der(q[7])" valueReference="225" description="Time derivative of q[7]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="183"/>
    </ScalarVariable>
    <!-- index 227 -->
    <ScalarVariable name="der(q[8])" valueReference="226" description="Time derivative of q[8]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="184"/>
    </ScalarVariable>
    <!-- index 228 -->
    <ScalarVariable name="der(q[9])" valueReference="227" description="Time derivative of q[9]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="185"/>
    </ScalarVariable>
    <!-- index 229 -->
    <ScalarVariable name="der(q[10])" valueReference="228" description="Time derivative of q[10]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="186"/>
    </ScalarVariable>
    <!-- index 230 -->
    <ScalarVariable name="der(q[11])" valueReference="229" description="Time derivative of q[11]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="187"/>
    </ScalarVariable>
    <!-- index 231 -->
    <ScalarVariable name="der(q[12])" valueReference="230" description="Time derivative of q[12]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="188"/>
    </ScalarVariable>
    <!-- index 232 -->
    <ScalarVariable name="der(q[13])" valueReference="231" description="Time derivative of q[13]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="189"/>
    </ScalarVariable>
    <!-- index 233 -->
    <ScalarVariable name="der(q[14])" valueReference="232" description="Time derivative of q[14]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="190"/>
    </ScalarVariable>
    <!-- index 234 -->
    <ScalarVariable name="der(q[15])" valueReference="233" description="Time derivative of q[15]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="191"/>
    </ScalarVariable>
    <!-- index 235 -->
    <ScalarVariable name="der(q[16])" valueReference="234" description="Time derivative of q[16]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="192"/>
    </ScalarVariable>
    <!-- index 236 -->
    <ScalarVariable name="der(q[17])" valueReference="235" description="Time derivative of q[17]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="193"/>
    </ScalarVariable>
    <!-- index 237 -->
    <ScalarVariable name="der(q[18])" valueReference="236" description="Time derivative of q[18]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="194"/>
    </ScalarVariable>
    <!-- index 238 -->
    <ScalarVariable name="der(q[19])" valueReference="237" description="Time derivative of q[19]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="195"/>
    </ScalarVariable>
    <!-- index 239 -->
    <ScalarVariable name="der(q[20])" valueReference="238" description="Time derivative of q[20]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="196"/>
    </ScalarVariable>
    <!-- index 240 -->
    <ScalarVariable name="der(q[21])" valueReference="239" description="Time derivative of q[21]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="197"/>
    </ScalarVariable>
    <!-- index 241 -->
    <ScalarVariable name="der(q[22])" valueReference="240" description="Time derivative of q[22]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="198"/>
    </ScalarVariable>
    <!-- index 242 -->
    <ScalarVariable name="der(q[23])" valueReference="241" description="Time derivative of q[23]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="199"/>
    </ScalarVariable>
    <!-- index 243 -->
    <ScalarVariable name="der(q[24])" valueReference="242" description="Time derivative of q[24]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="200"/>
    </ScalarVariable>
    <!-- index 244 -->
    <ScalarVariable name="der(q[25])" valueReference="243" description="Time derivative of q[25]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="201"/>
    </ScalarVariable>
    <!-- index 245 -->
    <ScalarVariable name="der(q[26])" valueReference="244" description="Time derivative of q[26]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="202"/>
    </ScalarVariable>
    <!-- index 246 -->
    <ScalarVariable name="der(q[27])" valueReference="245" description="Time derivative of q[27]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="203"/>
    </ScalarVariable>
    <!-- index 247 -->
    <ScalarVariable name="der(q[28])" valueReference="246" description="Time derivative of q[28]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="204"/>
    </ScalarVariable>
    <!-- index 248 -->
    <ScalarVariable name="der(q[29])" valueReference="247" description="Time derivative of q[29]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="205"/>
    </ScalarVariable>
    <!-- index 249 -->
    <ScalarVariable name="der(q[30])" valueReference="248" description="Time derivative of q[30]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="206"/>
    </ScalarVariable>
    <!-- index 250 -->
    <ScalarVariable name="der(q[31])" valueReference="249" description="Time derivative of q[31]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="207"/>
    </ScalarVariable>
    <!-- index 251 -->
    <ScalarVariable name="der(q[32])" valueReference="250" description="Time derivative of q[32]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="208"/>
    </ScalarVariable>
    <!-- index 252 -->
    <ScalarVariable name="der(q[33])" valueReference="251" description="Time derivative of q[33]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="209"/>
    </ScalarVariable>
    <!-- index 253 -->
    <ScalarVariable name="der(q[34])" valueReference="252" description="Time derivative of q[34]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="210"/>
    </ScalarVariable>
    <!-- index 254 -->
    <ScalarVariable name="der(q[35])" valueReference="253" description="Time derivative of q[35]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="211"/>
    </ScalarVariable>
    <!-- index 255 -->
    <ScalarVariable name="der(q[36])" valueReference="254" description="Time derivative of q[36]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="212"/>
    </ScalarVariable>
    <!-- index 256 -->
    <ScalarVariable name="der(q[37])" valueReference="255" description="Time derivative of q[37]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="213"/>
    </ScalarVariable>
    <!-- index 257 -->
    <ScalarVariable name="der(q[38])" valueReference="256" description="Time derivative of q[38]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="214"/>
    </ScalarVariable>
    <!-- index 258 -->
    <ScalarVariable name="der(q[39])" valueReference="257" description="Time derivative of q[39]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="215"/>
    </ScalarVariable>
    <!-- index 259 -->
    <ScalarVariable name="der(q[40])" valueReference="258" description="Time derivative of q[40]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="216"/>
    </ScalarVariable>
    <!-- index 260 -->
    <ScalarVariable name="der(q[41])" valueReference="259" description="Time derivative of q[41]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="217"/>
    </ScalarVariable>
    <!-- index 261 -->
    <ScalarVariable name="W_actuator" valueReference="260" description="Actuator work since the start, the integral of P_actuator; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 262 -->
    <ScalarVariable name="W_joint_damping" valueReference="261" description="Energy dissipated by film joint damping since the start, the integral of P_joint_damping; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 263 -->
    <ScalarVariable name="W_contact_damping" valueReference="262" description="Energy dissipated by contact damping since the start, the integral of P_contact_damping; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 264 -->
    <ScalarVariable name="W_drag" valueReference="263" description="Energy dissipated by hydrodynamic drag on the film since the start, the integral of P_drag; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 265 -->
    <ScalarVariable name="W_inertia_change" valueReference="264" description="Integral of P_inertia_change since the start (the energy the chapter's fin equation leaves unbalanced); a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 266 -->
    <ScalarVariable name="W_closure" valueReference="265" description="Work of the Baumgarte loop-closure correction since the start, the integral of P_closure; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 267 -->
    <ScalarVariable name="W_stored" valueReference="266" description="Stored energy gained since the start (fin kinetic + film and contact elastic + the outer water's kinetic), the integral of P_stored_rate; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 268 -->
    <ScalarVariable name="W_thrust" valueReference="267" description="Useful work delivered to the swimming body since the start, the integral of P_thrust = swim_speed * thrust; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 269 -->
    <ScalarVariable name="der(W_actuator)" valueReference="268" description="Time derivative of W_actuator: P_actuator" causality="local" variability="continuous" initial="calculated">
      <Real unit="W" derivative="261"/>
    </ScalarVariable>
    <!-- index 270 -->
    <ScalarVariable name="der(W_joint_damping)" valueReference="269" description="Time derivative of W_joint_damping: P_joint_damping" causality="local" variability="continuous" initial="calculated">
      <Real unit="W" derivative="262"/>
    </ScalarVariable>
    <!-- index 271 -->
    <ScalarVariable name="der(W_contact_damping)" valueReference="270" description="Time derivative of W_contact_damping: P_contact_damping" causality="local" variability="continuous" initial="calculated">
      <Real unit="W" derivative="263"/>
    </ScalarVariable>
    <!-- index 272 -->
    <ScalarVariable name="der(W_drag)" valueReference="271" description="Time derivative of W_drag: P_drag" causality="local" variability="continuous" initial="calculated">
      <Real unit="W" derivative="264"/>
    </ScalarVariable>
    <!-- index 273 -->
    <ScalarVariable name="der(W_inertia_change)" valueReference="272" description="Time derivative of W_inertia_change: P_inertia_change" causality="local" variability="continuous" initial="calculated">
      <Real unit="W" derivative="265"/>
    </ScalarVariable>
    <!-- index 274 -->
    <ScalarVariable name="der(W_closure)" valueReference="273" description="Time derivative of W_closure: P_closure" causality="local" variability="continuous" initial="calculated">
      <Real unit="W" derivative="266"/>
    </ScalarVariable>
    <!-- index 275 -->
    <ScalarVariable name="der(W_stored)" valueReference="274" description="Time derivative of W_stored: P_stored_rate" causality="local" variability="continuous" initial="calculated">
      <Real unit="W" derivative="267"/>
    </ScalarVariable>
    <!-- index 276 -->
    <ScalarVariable name="der(W_thrust)" valueReference="275" description="Time derivative of W_thrust: P_thrust" causality="local" variability="continuous" initial="calculated">
      <Real unit="W" derivative="268"/>
    </ScalarVariable>
    <!-- index 277 -->
    <ScalarVariable name="k_A" valueReference="276" description="Added-mass factor of the outer water's reactive force, k_A: Lighthill's elongated-body theory on the plate from the pivot to the bag's apex (0: off, the chapter's model; 1: strip theory; below 1: a 3-D correction)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 278 -->
    <ScalarVariable name="thrust_drag" valueReference="277" description="The drag's part of the thrust: -F_hydro_y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 279 -->
    <ScalarVariable name="thrust_reactive" valueReference="278" description="The outer water's reactive part of the thrust: -F_reactive_y (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 280 -->
    <ScalarVariable name="F_reactive_x" valueReference="279" description="Reactive force of the outer water on the fin and bag (the plate from the pivot to the apex), x component (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 281 -->
    <ScalarVariable name="F_reactive_y" valueReference="280" description="Reactive force of the outer water on the fin and bag (the plate from the pivot to the apex), y component (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 282 -->
    <ScalarVariable name="I_A" valueReference="281" description="Added inertia of the outer water about the pivot, k_A pi rho_w d^2 r^3 / 12, carried by the fin (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <!-- index 283 -->
    <ScalarVariable name="tau_R" valueReference="282" description="The stream's reactive torque on the fin, -m swim_speed r^2 sin(theta) omega (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 284 -->
    <ScalarVariable name="E_A" valueReference="283" description="Kinetic energy of the outer water moved by the plate (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 285 -->
    <ScalarVariable name="P_wake" valueReference="284" description="Energy flux into the wake at the tail, 1/2 m swim_speed sin(theta) w_r^2 (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 286 -->
    <ScalarVariable name="x_tail" valueReference="285" description="x of the tail of the plate the outer water sees, r cos(theta): the fin's line extended to the bag's rest apex (its excursion peak to peak sets the Strouhal number; the bag's own apex R21 is x_joint[21])" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 287 -->
    <ScalarVariable name="W_wake" valueReference="286" description="Energy carried off by the wake since the start, the integral of P_wake; a state" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 288 -->
    <ScalarVariable name="der(W_wake)" valueReference="287" description="Time derivative of W_wake: P_wake" causality="local" variability="continuous" initial="calculated">
      <Real unit="W" derivative="287"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="29" dependencies="29"/>
      <Unknown index="30" dependencies="30"/>
      <Unknown index="31" dependencies="27"/>
      <Unknown index="32" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="33" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="34" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="35" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="36" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="37" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="38" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="39" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="40" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="41" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="42" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="43" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="44" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="45" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="46" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="47" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="48" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="49" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="50" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="51" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="52" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="53" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="54" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="55" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="56" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="57" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="58" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="59" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="60" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="61" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="62" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="63" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="64" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="65" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="66" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="67" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="68" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="69" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="70" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="71" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="72" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="73" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="74" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="75" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="76" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies="177"/>
      <Unknown index="79" dependencies="177 178"/>
      <Unknown index="80" dependencies="177 178 179"/>
      <Unknown index="81" dependencies="177 178 179 180"/>
      <Unknown index="82" dependencies="177 178 179 180 181"/>
      <Unknown index="83" dependencies="177 178 179 180 181 182"/>
      <Unknown index="84" dependencies="177 178 179 180 181 182 183"/>
      <Unknown index="85" dependencies="177 178 179 180 181 182 183 184"/>
      <Unknown index="86" dependencies="177 178 179 180 181 182 183 184 185"/>
      <Unknown index="87" dependencies="177 178 179 180 181 182 183 184 185 186"/>
      <Unknown index="88" dependencies="177 178 179 180 181 182 183 184 185 186 187"/>
      <Unknown index="89" dependencies="177 178 179 180 181 182 183 184 185 186 187 188"/>
      <Unknown index="90" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189"/>
      <Unknown index="91" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190"/>
      <Unknown index="92" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191"/>
      <Unknown index="93" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192"/>
      <Unknown index="94" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193"/>
      <Unknown index="95" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194"/>
      <Unknown index="96" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195"/>
      <Unknown index="97" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196"/>
      <Unknown index="98" dependencies=""/>
      <Unknown index="99" dependencies="198"/>
      <Unknown index="100" dependencies="198 199"/>
      <Unknown index="101" dependencies="198 199 200"/>
      <Unknown index="102" dependencies="198 199 200 201"/>
      <Unknown index="103" dependencies="198 199 200 201 202"/>
      <Unknown index="104" dependencies="198 199 200 201 202 203"/>
      <Unknown index="105" dependencies="198 199 200 201 202 203 204"/>
      <Unknown index="106" dependencies="198 199 200 201 202 203 204 205"/>
      <Unknown index="107" dependencies="198 199 200 201 202 203 204 205 206"/>
      <Unknown index="108" dependencies="198 199 200 201 202 203 204 205 206 207"/>
      <Unknown index="109" dependencies="198 199 200 201 202 203 204 205 206 207 208"/>
      <Unknown index="110" dependencies="198 199 200 201 202 203 204 205 206 207 208 209"/>
      <Unknown index="111" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210"/>
      <Unknown index="112" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211"/>
      <Unknown index="113" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212"/>
      <Unknown index="114" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213"/>
      <Unknown index="115" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214"/>
      <Unknown index="116" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215"/>
      <Unknown index="117" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216"/>
      <Unknown index="118" dependencies=""/>
      <Unknown index="119" dependencies="177"/>
      <Unknown index="120" dependencies="177 178"/>
      <Unknown index="121" dependencies="177 178 179"/>
      <Unknown index="122" dependencies="177 178 179 180"/>
      <Unknown index="123" dependencies="177 178 179 180 181"/>
      <Unknown index="124" dependencies="177 178 179 180 181 182"/>
      <Unknown index="125" dependencies="177 178 179 180 181 182 183"/>
      <Unknown index="126" dependencies="177 178 179 180 181 182 183 184"/>
      <Unknown index="127" dependencies="177 178 179 180 181 182 183 184 185"/>
      <Unknown index="128" dependencies="177 178 179 180 181 182 183 184 185 186"/>
      <Unknown index="129" dependencies="177 178 179 180 181 182 183 184 185 186 187"/>
      <Unknown index="130" dependencies="177 178 179 180 181 182 183 184 185 186 187 188"/>
      <Unknown index="131" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189"/>
      <Unknown index="132" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190"/>
      <Unknown index="133" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191"/>
      <Unknown index="134" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192"/>
      <Unknown index="135" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193"/>
      <Unknown index="136" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194"/>
      <Unknown index="137" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195"/>
      <Unknown index="138" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196"/>
      <Unknown index="139" dependencies=""/>
      <Unknown index="140" dependencies="198"/>
      <Unknown index="141" dependencies="198 199"/>
      <Unknown index="142" dependencies="198 199 200"/>
      <Unknown index="143" dependencies="198 199 200 201"/>
      <Unknown index="144" dependencies="198 199 200 201 202"/>
      <Unknown index="145" dependencies="198 199 200 201 202 203"/>
      <Unknown index="146" dependencies="198 199 200 201 202 203 204"/>
      <Unknown index="147" dependencies="198 199 200 201 202 203 204 205"/>
      <Unknown index="148" dependencies="198 199 200 201 202 203 204 205 206"/>
      <Unknown index="149" dependencies="198 199 200 201 202 203 204 205 206 207"/>
      <Unknown index="150" dependencies="198 199 200 201 202 203 204 205 206 207 208"/>
      <Unknown index="151" dependencies="198 199 200 201 202 203 204 205 206 207 208 209"/>
      <Unknown index="152" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210"/>
      <Unknown index="153" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211"/>
      <Unknown index="154" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212"/>
      <Unknown index="155" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213"/>
      <Unknown index="156" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214"/>
      <Unknown index="157" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215"/>
      <Unknown index="158" dependencies="198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216"/>
      <Unknown index="159" dependencies="27 30"/>
      <Unknown index="160" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="161" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="162" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="163" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="164" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="165" dependencies="27 28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="166" dependencies="27 28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="167" dependencies="177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="168" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="169" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="170" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="171" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="172" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="173" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="174" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="175" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="176" dependencies="27 28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="261" dependencies="261"/>
      <Unknown index="262" dependencies="262"/>
      <Unknown index="263" dependencies="263"/>
      <Unknown index="264" dependencies="264"/>
      <Unknown index="265" dependencies="265"/>
      <Unknown index="266" dependencies="266"/>
      <Unknown index="267" dependencies="267"/>
      <Unknown index="268" dependencies="268"/>
      <Unknown index="278" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="279" dependencies="27 28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="280" dependencies="27 28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="281" dependencies="27 28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="282" dependencies=""/>
      <Unknown index="283" dependencies="28 29 30"/>
      <Unknown index="284" dependencies="28 29 30"/>
      <Unknown index="285" dependencies="28 29 30"/>
      <Unknown index="286" dependencies="29"/>
      <Unknown index="287" dependencies="287"/>
    </Outputs>
    <Derivatives>
      <Unknown index="218" dependencies="30"/>
      <Unknown index="219" dependencies="27 28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="220" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="221" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="222" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="223" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="224" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="225" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="226" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="227" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="228" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="229" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="230" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="231" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="232" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="233" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="234" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="235" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="236" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="237" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="238" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="239" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="240" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="241" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="242" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="243" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="244" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="245" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="246" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="247" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="248" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="249" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="250" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="251" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="252" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="253" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="254" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="255" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="256" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="257" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="258" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="259" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="260" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="269" dependencies="27 30"/>
      <Unknown index="270" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="271" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="272" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="273" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="274" dependencies="28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="275" dependencies="27 28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="276" dependencies="27 28 29 30 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217"/>
      <Unknown index="288" dependencies="28 29 30"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="102"/>
      <Unknown index="103"/>
      <Unknown index="104"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="131"/>
      <Unknown index="132"/>
      <Unknown index="133"/>
      <Unknown index="134"/>
      <Unknown index="135"/>
      <Unknown index="136"/>
      <Unknown index="137"/>
      <Unknown index="138"/>
      <Unknown index="139"/>
      <Unknown index="140"/>
      <Unknown index="141"/>
      <Unknown index="142"/>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
      <Unknown index="150"/>
      <Unknown index="151"/>
      <Unknown index="152"/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="160"/>
      <Unknown index="161"/>
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="172"/>
      <Unknown index="173"/>
      <Unknown index="174"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="181"/>
      <Unknown index="182"/>
      <Unknown index="183"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
      <Unknown index="191"/>
      <Unknown index="192"/>
      <Unknown index="193"/>
      <Unknown index="194"/>
      <Unknown index="195"/>
      <Unknown index="196"/>
      <Unknown index="197"/>
      <Unknown index="198"/>
      <Unknown index="199"/>
      <Unknown index="200"/>
      <Unknown index="201"/>
      <Unknown index="202"/>
      <Unknown index="203"/>
      <Unknown index="204"/>
      <Unknown index="205"/>
      <Unknown index="206"/>
      <Unknown index="207"/>
      <Unknown index="208"/>
      <Unknown index="209"/>
      <Unknown index="210"/>
      <Unknown index="211"/>
      <Unknown index="212"/>
      <Unknown index="213"/>
      <Unknown index="214"/>
      <Unknown index="215"/>
      <Unknown index="216"/>
      <Unknown index="217"/>
      <Unknown index="218"/>
      <Unknown index="219"/>
      <Unknown index="220"/>
      <Unknown index="221"/>
      <Unknown index="222"/>
      <Unknown index="223"/>
      <Unknown index="224"/>
      <Unknown index="225"/>
      <Unknown index="226"/>
      <Unknown index="227"/>
      <Unknown index="228"/>
      <Unknown index="229"/>
      <Unknown index="230"/>
      <Unknown index="231"/>
      <Unknown index="232"/>
      <Unknown index="233"/>
      <Unknown index="234"/>
      <Unknown index="235"/>
      <Unknown index="236"/>
      <Unknown index="237"/>
      <Unknown index="238"/>
      <Unknown index="239"/>
      <Unknown index="240"/>
      <Unknown index="241"/>
      <Unknown index="242"/>
      <Unknown index="243"/>
      <Unknown index="244"/>
      <Unknown index="245"/>
      <Unknown index="246"/>
      <Unknown index="247"/>
      <Unknown index="248"/>
      <Unknown index="249"/>
      <Unknown index="250"/>
      <Unknown index="251"/>
      <Unknown index="252"/>
      <Unknown index="253"/>
      <Unknown index="254"/>
      <Unknown index="255"/>
      <Unknown index="256"/>
      <Unknown index="257"/>
      <Unknown index="258"/>
      <Unknown index="259"/>
      <Unknown index="260"/>
      <Unknown index="261"/>
      <Unknown index="262"/>
      <Unknown index="263"/>
      <Unknown index="264"/>
      <Unknown index="265"/>
      <Unknown index="266"/>
      <Unknown index="267"/>
      <Unknown index="268"/>
      <Unknown index="269"/>
      <Unknown index="270"/>
      <Unknown index="271"/>
      <Unknown index="272"/>
      <Unknown index="273"/>
      <Unknown index="274"/>
      <Unknown index="275"/>
      <Unknown index="276"/>
      <Unknown index="278"/>
      <Unknown index="279"/>
      <Unknown index="280"/>
      <Unknown index="281"/>
      <Unknown index="282"/>
      <Unknown index="283"/>
      <Unknown index="284"/>
      <Unknown index="285"/>
      <Unknown index="286"/>
      <Unknown index="287"/>
      <Unknown index="288"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
