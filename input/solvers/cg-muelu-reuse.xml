<!-- PPE solver preset: Belos CG with MueLu smoothed aggregation, a hierarchy kept for up to 100 solves (Preconditioner
     Reuse, rebuilt when a solve needs more than twice the fewest iterations it has given) and a V-cycle made
     cheap for that: one sweep of Jacobi damped by 0.8 before and after on every level (cg-muelu.xml has two
     damped by 0.6). A kept hierarchy ages, so what it saves is the work of each of its cycles: in the SPHERIC
     Test 2 box impact (d0 = 0.02 m, 60 steps from t = 0.4 s) 17.5 CG iterations a step against cg-muelu.xml's
     16.8 at 0.7-0.8 times its solve, and 0.77-0.95 times CG + Jacobi's solve there (doc/performance.md, "A cheaper
     V-cycle for a kept hierarchy"). On the finest level 0.8 < 2 / lambda_max(D^-1 A) by the Gershgorin bound of
     cg-chebyshev.xml, which makes the V-cycle symmetric positive definite there; the coarse levels carry no
     such bound (as in cg-muelu.xml). Coarsest level (at most 2000 rows): four sweeps of symmetric Gauss-Seidel. -->
<ParameterList name="mpsflow">
  <ParameterList name="Linear Solver">
    <Parameter name="Solver" type="string" value="CG"/>
    <ParameterList name="Solver Parameters">
      <Parameter name="Convergence Tolerance" type="double" value="1e-6"/>
      <Parameter name="Maximum Iterations" type="int" value="2000"/>
    </ParameterList>
    <Parameter name="Preconditioner" type="string" value="MueLu"/>
    <Parameter name="Preconditioner Reuse" type="int" value="100"/>
    <ParameterList name="Preconditioner Parameters">
      <Parameter name="verbosity" type="string" value="none"/>
      <Parameter name="multigrid algorithm" type="string" value="sa"/>
      <Parameter name="max levels" type="int" value="10"/>
      <Parameter name="coarse: max size" type="int" value="2000"/>
      <Parameter name="aggregation: type" type="string" value="uncoupled"/>
      <Parameter name="smoother: type" type="string" value="RELAXATION"/>
      <ParameterList name="smoother: params">
        <Parameter name="relaxation: type" type="string" value="Jacobi"/>
        <Parameter name="relaxation: sweeps" type="int" value="1"/>
        <Parameter name="relaxation: damping factor" type="double" value="0.8"/>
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
