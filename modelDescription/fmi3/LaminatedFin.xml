<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="LaminatedFin" instantiationToken="{00a62492-29ec-0001-f418-c9cec5e85e25}" description="Laminated fin robot: a rigid fin on a motor joint inside a closed loop of 40 massless film links (refinement m = 1), penalty contact, one-sided drag, enclosed-fluid inertia and (k_A &gt; 0) the outer water's reactive force" author="lamfin" version="0.1.0" generationTool="lamfin fmu-build" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="LaminatedFin" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" providesEvaluateDiscreteStates="false" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="LaminatedFin" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" providesEvaluateDiscreteStates="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false"/>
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
    <Float64Type name="Dimensionless" quantity="Dimensionless" unit="1"/>
    <Float64Type name="InverseTime" quantity="InverseTime" unit="1/s"/>
    <Float64Type name="Energy" quantity="Energy" unit="J"/>
    <Float64Type name="Force" quantity="Force" unit="N"/>
    <Float64Type name="Torque" quantity="Torque" unit="N.m"/>
    <Float64Type name="RotationalDampingConstant" quantity="RotationalDampingConstant" unit="N.m.s/rad"/>
    <Float64Type name="FlexuralRigidity" quantity="FlexuralRigidity" unit="N.m2" displayUnit="gf.cm2"/>
    <Float64Type name="TranslationalDampingConstant" quantity="TranslationalDampingConstant" unit="N.s/m"/>
    <Float64Type name="TranslationalSpringConstant" quantity="TranslationalSpringConstant" unit="N/m"/>
    <Float64Type name="Power" quantity="Power" unit="W"/>
    <Float64Type name="MomentOfInertia" quantity="MomentOfInertia" unit="kg.m2"/>
    <Float64Type name="Density" quantity="Density" unit="kg/m3"/>
    <Float64Type name="Length" quantity="Length" unit="m"/>
    <Float64Type name="Velocity" quantity="Velocity" unit="m/s"/>
    <Float64Type name="Angle" quantity="Angle" unit="rad" displayUnit="deg"/>
    <Float64Type name="AngularVelocity" quantity="AngularVelocity" unit="rad/s"/>
    <Float64Type name="AngularAcceleration" quantity="AngularAcceleration" unit="rad/s2"/>
    <Float64Type name="Time" quantity="Time" unit="s"/>
    <EnumerationType name="IntegratorKind">
      <Item name="rk_gill" value="1" description="Runge-Kutta-Gill, fixed step dt_internal (the chapter's method)"/>
      <Item name="rk4" value="2" description="Classical fourth-order Runge-Kutta, fixed step dt_internal"/>
      <Item name="dopri5" value="3" description="Dormand-Prince 5(4), adaptive (rtol, atol), steps of at most dt_internal"/>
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
    <Float64 name="inertia_fin" valueReference="0" description="Moment of inertia of the rigid fin about its pivot, I_R" causality="parameter" variability="tunable" initial="exact" declaredType="MomentOfInertia" min="0" start="0.0004033"/>
    <Float64 name="fin_length" valueReference="1" description="Length of the fin plate from the pivot to the start of its round tip cap, L_fin" causality="parameter" variability="tunable" initial="exact" declaredType="Length" min="0" max="0.09797858921465329" start="0.08"/>
    <Float64 name="fin_half_thickness" valueReference="2" description="Half-thickness of the fin plate, h (also the tip cap's radius)" causality="parameter" variability="tunable" initial="exact" declaredType="Length" min="0" max="0.01" start="0.001"/>
    <Float64 name="base_half_width" valueReference="3" description="Half the distance between the film's fixed base joints, a: R1 at (+a, 0), L1 at (-a, 0)" causality="parameter" variability="fixed" initial="exact" declaredType="Length" min="0" start="0.01"/>
    <Float64 name="link_length" valueReference="4" description="Length of one film link of the chapter's film (refinement m divides it), l" causality="parameter" variability="fixed" initial="exact" declaredType="Length" min="0" start="0.005"/>
    <Float64 name="depth" valueReference="5" description="Depth of fin and film out of the plane, d" causality="parameter" variability="tunable" initial="exact" declaredType="Length" min="0" start="0.1"/>
    <Float64 name="EI" valueReference="6" description="Flexural rigidity of the film, EI; joint stiffness k = 2 EI / l (3.14 gf cm^2)" causality="parameter" variability="tunable" initial="exact" declaredType="FlexuralRigidity" min="0" start="3.0792881000000003e-6"/>
    <Float64 name="joint_damping" valueReference="7" description="Damping of one film joint of the chapter's 5 mm link, b" causality="parameter" variability="tunable" initial="exact" declaredType="RotationalDampingConstant" min="0" start="0.004"/>
    <Float64 name="contact_stiffness" valueReference="8" description="Penalty stiffness of one fin-joint contact of the chapter's film, K_p" causality="parameter" variability="tunable" initial="exact" declaredType="TranslationalSpringConstant" min="0" start="300"/>
    <Float64 name="contact_damping" valueReference="9" description="Penalty damping of one fin-joint contact of the chapter's film, B_p" causality="parameter" variability="tunable" initial="exact" declaredType="TranslationalDampingConstant" min="0" start="0.1"/>
    <Float64 name="fluid_density" valueReference="10" description="Density of the enclosed insulating fluid (Fluorinert FC-3283), rho" causality="parameter" variability="tunable" initial="exact" declaredType="Density" min="0" start="1830"/>
    <Float64 name="water_density" valueReference="11" description="Density of the surrounding water, rho_w" causality="parameter" variability="tunable" initial="exact" declaredType="Density" min="0" start="1000"/>
    <Float64 name="drag_coefficient" valueReference="12" description="Drag coefficient of a film link moving outward, C_d" causality="parameter" variability="tunable" initial="exact" declaredType="Dimensionless" min="0" start="1.3"/>
    <Float64 name="tau_max" valueReference="13" description="Actuator torque limit: the applied torque is the input clamped to +-tau_max" causality="parameter" variability="tunable" initial="exact" declaredType="Torque" min="0" start="0.0588"/>
    <Float64 name="rest_r1" valueReference="14" description="Rest angle of joint R1 (Eq. 18), also its initial angle" causality="parameter" variability="fixed" initial="exact" declaredType="Angle" min="-3.141592653589793" max="3.141592653589793" start="1.6207548058369075"/>
    <Float64 name="rest_r17" valueReference="15" description="Rest angle of joint R17, the right bend at the fin's tip height (Eq. 18)" causality="parameter" variability="fixed" initial="exact" declaredType="Angle" min="-3.141592653589793" max="3.141592653589793" start="0.2547342949870764"/>
    <Float64 name="rest_r21" valueReference="16" description="Rest angle of joint R21, the apex (Eq. 18)" causality="parameter" variability="fixed" initial="exact" declaredType="Angle" min="-3.141592653589793" max="3.141592653589793" start="2.532207454597469"/>
    <Float64 name="rest_l1" valueReference="17" description="Rest angle of joint L1 (Eq. 18)" causality="parameter" variability="fixed" initial="exact" declaredType="Angle" min="-3.141592653589793" max="3.141592653589793" start="1.520838022285811"/>
    <Float64 name="rest_l17" valueReference="18" description="Rest angle of joint L17, the left bend at the fin's tip height (Eq. 18)" causality="parameter" variability="fixed" initial="exact" declaredType="Angle" min="-3.141592653589793" max="3.141592653589793" start="-0.2547342949870764"/>
    <Float64 name="theta_start" valueReference="19" description="Initial fin angle, counter-clockwise from +x (pi/2: along +y, at rest)" causality="parameter" variability="fixed" initial="exact" declaredType="Angle" min="0" max="3.141592653589793" start="1.5707963267948966"/>
    <Float64 name="omega_start" valueReference="20" description="Initial fin angular rate" causality="parameter" variability="fixed" initial="exact" declaredType="AngularVelocity" start="0"/>
    <Float64 name="closure_gain" valueReference="21" description="Baumgarte gain holding the loop closure: the residual decays as exp(-beta t)" causality="parameter" variability="tunable" initial="exact" declaredType="InverseTime" min="0" start="20"/>
    <Float64 name="dt_internal" valueReference="22" description="Largest internal integration step (the fixed step of RK-Gill and RK4) (Co-Simulation only)" causality="parameter" variability="tunable" initial="exact" declaredType="Time" min="0" start="0.001"/>
    <Float64 name="rtol" valueReference="23" description="Relative tolerance of the adaptive integrator (Co-Simulation only)" causality="parameter" variability="tunable" initial="exact" declaredType="Dimensionless" min="0" max="1" start="1e-6"/>
    <Float64 name="atol" valueReference="24" description="Absolute tolerance of the adaptive integrator (on angles and rates) (Co-Simulation only)" causality="parameter" variability="tunable" initial="exact" declaredType="Dimensionless" min="0" start="1e-9"/>
    <Enumeration name="integrator" valueReference="25" description="Integrator of the Co-Simulation interface (unused in Model Exchange)" causality="parameter" variability="tunable" initial="exact" declaredType="IntegratorKind" start="1"/>
    <Float64 name="tau_A" valueReference="26" description="Actuator torque asked for; the plant applies it clamped to +-tau_max" causality="input" variability="continuous" declaredType="Torque" start="0"/>
    <Float64 name="swim_speed" valueReference="27" description="Swimming speed U of the body toward -y: the water streams past the film at (0, U) (0: still water; negative: backing up)" causality="input" variability="continuous" declaredType="Velocity" start="0"/>
    <Float64 name="theta" valueReference="28" description="Fin angle, counter-clockwise from +x (pi/2 at rest); a state" causality="output" variability="continuous" initial="calculated" declaredType="Angle"/>
    <Float64 name="omega" valueReference="29" description="Fin angular rate; a state" causality="output" variability="continuous" initial="calculated" declaredType="AngularVelocity"/>
    <Float64 name="tau_applied" valueReference="30" description="Actuator torque applied (tau_A clamped to +-tau_max)" causality="output" variability="continuous" initial="calculated" declaredType="Torque"/>
    <Float64 name="tau_p" valueReference="31" description="Torque of the film's contact forces on the fin about the pivot" causality="output" variability="continuous" initial="calculated" declaredType="Torque"/>
    <Float64 name="I_F" valueReference="32" description="Inertia of the fluid enclosed by the film, carried by the fin" causality="output" variability="continuous" initial="calculated" declaredType="MomentOfInertia"/>
    <Float64 name="F_contact_x" valueReference="33" description="Total contact force on the fin, x component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_contact_y" valueReference="34" description="Total contact force on the fin, y component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="f_contact" valueReference="35" description="Magnitude of the contact force on film joint R1 ... L20 (41 entries)" causality="output" variability="continuous" initial="calculated" declaredType="Force">
      <Dimension start="41"/>
    </Float64>
    <Float64 name="x_joint" valueReference="76" description="x of film joint R1 ... L20 (41 entries)" causality="output" variability="continuous" initial="calculated" declaredType="Length">
      <Dimension start="41"/>
    </Float64>
    <Float64 name="y_joint" valueReference="117" description="y of film joint R1 ... L20 (41 entries)" causality="output" variability="continuous" initial="calculated" declaredType="Length">
      <Dimension start="41"/>
    </Float64>
    <Float64 name="P_actuator" valueReference="158" description="Actuator power tau_applied * omega" causality="output" variability="continuous" initial="calculated" declaredType="Power"/>
    <Float64 name="P_joint_damping" valueReference="159" description="Power dissipated by film joint damping" causality="output" variability="continuous" initial="calculated" declaredType="Power"/>
    <Float64 name="P_contact_damping" valueReference="160" description="Power dissipated by contact damping" causality="output" variability="continuous" initial="calculated" declaredType="Power"/>
    <Float64 name="P_drag" valueReference="161" description="Power dissipated by hydrodynamic drag on the film" causality="output" variability="continuous" initial="calculated" declaredType="Power"/>
    <Float64 name="P_inertia_change" valueReference="162" description="1/2 dI_F/dt omega^2, left unbalanced by the chapter's fin equation" causality="output" variability="continuous" initial="calculated" declaredType="Power"/>
    <Float64 name="P_closure" valueReference="163" description="Work rate of the Baumgarte loop-closure correction" causality="output" variability="continuous" initial="calculated" declaredType="Power"/>
    <Float64 name="P_stored_rate" valueReference="164" description="Rate of change of stored energy (kinetic + elastic, + the outer water's kinetic energy E_A)" causality="output" variability="continuous" initial="calculated" declaredType="Power"/>
    <Float64 name="P_thrust" valueReference="165" description="Useful power delivered to the swimming body, swim_speed * thrust" causality="output" variability="continuous" initial="calculated" declaredType="Power"/>
    <Float64 name="closure_residual" valueReference="166" description="Film loop closure residual (as a length)" causality="output" variability="continuous" initial="calculated" declaredType="Length"/>
    <Float64 name="F_hydro_x" valueReference="167" description="Force of the water on the film, summed over the links, x component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_hydro_y" valueReference="168" description="Force of the water on the film, summed over the links, y component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_pivot_x" valueReference="169" description="Force of the fin on the body at the pivot, x component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_pivot_y" valueReference="170" description="Force of the fin on the body at the pivot, y component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_base_R_x" valueReference="171" description="Force of the film on the body at base joint R1, x component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_base_R_y" valueReference="172" description="Force of the film on the body at base joint R1, y component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_base_L_x" valueReference="173" description="Force of the film on the body at base joint L1, x component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_base_L_y" valueReference="174" description="Force of the film on the body at base joint L1, y component" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="thrust" valueReference="175" description="Thrust on the body along its swimming direction (-y): thrust_drag + thrust_reactive" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="q" valueReference="176" description="Relative angle of film joint R1 ... L20 (41 entries) (a state)" causality="local" variability="continuous" initial="calculated" declaredType="Angle">
      <Dimension start="41"/>
    </Float64>
    <Float64 name="der(theta)" valueReference="217" description="Time derivative of theta" causality="local" variability="continuous" initial="calculated" declaredType="AngularVelocity" derivative="28"/>
    <Float64 name="der(omega)" valueReference="218" description="Time derivative of omega" causality="local" variability="continuous" initial="calculated" declaredType="AngularAcceleration" derivative="29"/>
    <Float64 name="der(q)" valueReference="219" description="Time derivative of q" causality="local" variability="continuous" initial="calculated" declaredType="AngularVelocity" derivative="176">
      <Dimension start="41"/>
    </Float64>
    <Float64 name="W_actuator" valueReference="260" description="Actuator work since the start, the integral of P_actuator; a state" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="W_joint_damping" valueReference="261" description="Energy dissipated by film joint damping since the start, the integral of P_joint_damping; a state" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="W_contact_damping" valueReference="262" description="Energy dissipated by contact damping since the start, the integral of P_contact_damping; a state" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="W_drag" valueReference="263" description="Energy dissipated by hydrodynamic drag on the film since the start, the integral of P_drag; a state" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="W_inertia_change" valueReference="264" description="Integral of P_inertia_change since the start (the energy the chapter's fin equation leaves unbalanced); a state" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="W_closure" valueReference="265" description="Work of the Baumgarte loop-closure correction since the start, the integral of P_closure; a state" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="W_stored" valueReference="266" description="Stored energy gained since the start (fin kinetic + film and contact elastic + the outer water's kinetic), the integral of P_stored_rate; a state" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="W_thrust" valueReference="267" description="Useful work delivered to the swimming body since the start, the integral of P_thrust = swim_speed * thrust; a state" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="der(W_actuator)" valueReference="268" description="Time derivative of W_actuator: P_actuator" causality="local" variability="continuous" initial="calculated" declaredType="Power" derivative="260"/>
    <Float64 name="der(W_joint_damping)" valueReference="269" description="Time derivative of W_joint_damping: P_joint_damping" causality="local" variability="continuous" initial="calculated" declaredType="Power" derivative="261"/>
    <Float64 name="der(W_contact_damping)" valueReference="270" description="Time derivative of W_contact_damping: P_contact_damping" causality="local" variability="continuous" initial="calculated" declaredType="Power" derivative="262"/>
    <Float64 name="der(W_drag)" valueReference="271" description="Time derivative of W_drag: P_drag" causality="local" variability="continuous" initial="calculated" declaredType="Power" derivative="263"/>
    <Float64 name="der(W_inertia_change)" valueReference="272" description="Time derivative of W_inertia_change: P_inertia_change" causality="local" variability="continuous" initial="calculated" declaredType="Power" derivative="264"/>
    <Float64 name="der(W_closure)" valueReference="273" description="Time derivative of W_closure: P_closure" causality="local" variability="continuous" initial="calculated" declaredType="Power" derivative="265"/>
    <Float64 name="der(W_stored)" valueReference="274" description="Time derivative of W_stored: P_stored_rate" causality="local" variability="continuous" initial="calculated" declaredType="Power" derivative="266"/>
    <Float64 name="der(W_thrust)" valueReference="275" description="Time derivative of W_thrust: P_thrust" causality="local" variability="continuous" initial="calculated" declaredType="Power" derivative="267"/>
    <Float64 name="k_A" valueReference="276" description="Added-mass factor of the outer water's reactive force, k_A: Lighthill's elongated-body theory on the plate from the pivot to the bag's apex (0: off, the chapter's model; 1: strip theory; below 1: a 3-D correction)" causality="parameter" variability="tunable" initial="exact" declaredType="Dimensionless" min="0" start="0"/>
    <Float64 name="thrust_drag" valueReference="277" description="The drag's part of the thrust: -F_hydro_y" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="thrust_reactive" valueReference="278" description="The outer water's reactive part of the thrust: -F_reactive_y (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_reactive_x" valueReference="279" description="Reactive force of the outer water on the fin and bag (the plate from the pivot to the apex), x component (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="F_reactive_y" valueReference="280" description="Reactive force of the outer water on the fin and bag (the plate from the pivot to the apex), y component (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated" declaredType="Force"/>
    <Float64 name="I_A" valueReference="281" description="Added inertia of the outer water about the pivot, k_A pi rho_w d^2 r^3 / 12, carried by the fin (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated" declaredType="MomentOfInertia"/>
    <Float64 name="tau_R" valueReference="282" description="The stream's reactive torque on the fin, -m swim_speed r^2 sin(theta) omega (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated" declaredType="Torque"/>
    <Float64 name="E_A" valueReference="283" description="Kinetic energy of the outer water moved by the plate (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="P_wake" valueReference="284" description="Energy flux into the wake at the tail, 1/2 m swim_speed sin(theta) w_r^2 (0 at k_A = 0)" causality="output" variability="continuous" initial="calculated" declaredType="Power"/>
    <Float64 name="x_tail" valueReference="285" description="x of the tail of the plate the outer water sees, r cos(theta): the fin's line extended to the bag's rest apex (its excursion peak to peak sets the Strouhal number; the bag's own apex R21 is x_joint[21])" causality="output" variability="continuous" initial="calculated" declaredType="Length"/>
    <Float64 name="W_wake" valueReference="286" description="Energy carried off by the wake since the start, the integral of P_wake; a state" causality="output" variability="continuous" initial="calculated" declaredType="Energy"/>
    <Float64 name="der(W_wake)" valueReference="287" description="Time derivative of W_wake: P_wake" causality="local" variability="continuous" initial="calculated" declaredType="Power" derivative="286"/>
    <Float64 name="contact_depth" valueReference="1073741825" description="Contact penetration of each film joint (in the order of f_contact), positive in contact: the event indicators" causality="local" variability="continuous" initial="calculated" declaredType="Length">
      <Dimension start="41"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="28" dependencies="28"/>
    <Output valueReference="29" dependencies="29"/>
    <Output valueReference="30" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 276"/>
    <Output valueReference="31" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="32" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 176 276"/>
    <Output valueReference="33" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="34" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="35" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="76" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 176 276"/>
    <Output valueReference="117" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 176 276"/>
    <Output valueReference="158" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 29 276"/>
    <Output valueReference="159" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="160" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="161" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="162" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="163" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="164" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 176 276"/>
    <Output valueReference="165" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 176 276"/>
    <Output valueReference="166" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 176 276"/>
    <Output valueReference="167" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="168" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="169" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="170" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="171" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="172" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="173" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="174" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="175" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 176 276"/>
    <Output valueReference="260" dependencies="260"/>
    <Output valueReference="261" dependencies="261"/>
    <Output valueReference="262" dependencies="262"/>
    <Output valueReference="263" dependencies="263"/>
    <Output valueReference="264" dependencies="264"/>
    <Output valueReference="265" dependencies="265"/>
    <Output valueReference="266" dependencies="266"/>
    <Output valueReference="267" dependencies="267"/>
    <Output valueReference="277" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <Output valueReference="278" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 176 276"/>
    <Output valueReference="279" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 176 276"/>
    <Output valueReference="280" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 176 276"/>
    <Output valueReference="281" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 276"/>
    <Output valueReference="282" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 276"/>
    <Output valueReference="283" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 276"/>
    <Output valueReference="284" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 276"/>
    <Output valueReference="285" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 28 276"/>
    <Output valueReference="286" dependencies="286"/>
    <ContinuousStateDerivative valueReference="217" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 29 276"/>
    <ContinuousStateDerivative valueReference="218" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 176 276"/>
    <ContinuousStateDerivative valueReference="219" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <ContinuousStateDerivative valueReference="268" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 29 276"/>
    <ContinuousStateDerivative valueReference="269" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <ContinuousStateDerivative valueReference="270" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <ContinuousStateDerivative valueReference="271" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <ContinuousStateDerivative valueReference="272" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <ContinuousStateDerivative valueReference="273" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 176 276"/>
    <ContinuousStateDerivative valueReference="274" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 176 276"/>
    <ContinuousStateDerivative valueReference="275" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 176 276"/>
    <ContinuousStateDerivative valueReference="287" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 27 28 29 276"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="34"/>
    <InitialUnknown valueReference="35"/>
    <InitialUnknown valueReference="76"/>
    <InitialUnknown valueReference="117"/>
    <InitialUnknown valueReference="158"/>
    <InitialUnknown valueReference="159"/>
    <InitialUnknown valueReference="160"/>
    <InitialUnknown valueReference="161"/>
    <InitialUnknown valueReference="162"/>
    <InitialUnknown valueReference="163"/>
    <InitialUnknown valueReference="164"/>
    <InitialUnknown valueReference="165"/>
    <InitialUnknown valueReference="166"/>
    <InitialUnknown valueReference="167"/>
    <InitialUnknown valueReference="168"/>
    <InitialUnknown valueReference="169"/>
    <InitialUnknown valueReference="170"/>
    <InitialUnknown valueReference="171"/>
    <InitialUnknown valueReference="172"/>
    <InitialUnknown valueReference="173"/>
    <InitialUnknown valueReference="174"/>
    <InitialUnknown valueReference="175"/>
    <InitialUnknown valueReference="176"/>
    <InitialUnknown valueReference="217"/>
    <InitialUnknown valueReference="218"/>
    <InitialUnknown valueReference="219"/>
    <InitialUnknown valueReference="260"/>
    <InitialUnknown valueReference="261"/>
    <InitialUnknown valueReference="262"/>
    <InitialUnknown valueReference="263"/>
    <InitialUnknown valueReference="264"/>
    <InitialUnknown valueReference="265"/>
    <InitialUnknown valueReference="266"/>
    <InitialUnknown valueReference="267"/>
    <InitialUnknown valueReference="268"/>
    <InitialUnknown valueReference="269"/>
    <InitialUnknown valueReference="270"/>
    <InitialUnknown valueReference="271"/>
    <InitialUnknown valueReference="272"/>
    <InitialUnknown valueReference="273"/>
    <InitialUnknown valueReference="274"/>
    <InitialUnknown valueReference="275"/>
    <InitialUnknown valueReference="277"/>
    <InitialUnknown valueReference="278"/>
    <InitialUnknown valueReference="279"/>
    <InitialUnknown valueReference="280"/>
    <InitialUnknown valueReference="281"/>
    <InitialUnknown valueReference="282"/>
    <InitialUnknown valueReference="283"/>
    <InitialUnknown valueReference="284"/>
    <InitialUnknown valueReference="285"/>
    <InitialUnknown valueReference="286"/>
    <InitialUnknown valueReference="287"/>
    <EventIndicator valueReference="1073741825"/>
  </ModelStructure>
</fmiModelDescription>
