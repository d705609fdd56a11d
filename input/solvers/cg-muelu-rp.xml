<!-- PPE solver preset: cg-muelu.xml (Belos CG, MueLu smoothed aggregation, one V-cycle, two Jacobi sweeps damped
     by 0.6, symmetric Gauss-Seidel on the coarsest level) with MueLu's "reuse: type" = RP: while the PPE's pattern
     stays the same (Linear Solver/Keep Structure, on by default) the hierarchy's R and P serve the next step and
     only its coarse operators (R A P) and smoothers are recomputed (MueLu::ReuseTpetraPreconditioner); a new
     pattern builds a new hierarchy. For scenes at rest or nearly so: on the 3D tank at rest at d0 = 5 mm the
     set-up falls from 57 to 12 ms a step at the same CG iterations (doc/performance.md, "The PPE's structure kept
     while its pattern is"); in a dam break the pattern changes at nearly every step and this is cg-muelu.xml. -->
<ParameterList name="mpsflow">
  <ParameterList name="Linear Solver">
    <Parameter name="Solver" type="string" value="CG"/>
    <ParameterList name="Solver Parameters">
      <Parameter name="Convergence Tolerance" type="double" value="1e-8"/>
      <Parameter name="Maximum Iterations" type="int" value="2000"/>
    </ParameterList>
    <Parameter name="Preconditioner" type="string" value="MueLu"/>
    <ParameterList name="Preconditioner Parameters">
      <Parameter name="verbosity" type="string" value="none"/>
      <Parameter name="reuse: type" type="string" value="RP"/>
      <Parameter name="multigrid algorithm" type="string" value="sa"/>
      <Parameter name="max levels" type="int" value="10"/>
      <Parameter name="coarse: max size" type="int" value="2000"/>
      <Parameter name="aggregation: type" type="string" value="uncoupled"/>
      <Parameter name="smoother: type" type="string" value="RELAXATION"/>
      <ParameterList name="smoother: params">
        <Parameter name="relaxation: type" type="string" value="Jacobi"/>
        <Parameter name="relaxation: sweeps" type="int" value="2"/>
        <Parameter name="relaxation: damping factor" type="double" value="0.6"/>
      </ParameterList>
      <Parameter name="coarse: type" type="string" value="RELAXATION"/>
      <ParameterList name="coarse: params">
        <Parameter name="relaxation: type" type="string" value="Symmetric Gauss-Seidel"/>
        <Parameter name="relaxation: sweeps" type="int" value="4"/>
      </ParameterList>
      <Parameter name="repartition: enable" type="bool" value="false"/>
    </ParameterList>
  </ParameterList>
</ParameterList>
