<!-- PPE solver preset: Belos CG with an Ifpack2 Chebyshev polynomial (degree 2) preconditioner.
     The polynomial is built on [lambda_max / ratio, lambda_max] of D^-1 A. Ifpack2's power-iteration estimate of
     lambda_max can fall short of the true largest eigenvalue; above the interval the polynomial preconditioner turns
     negative and CG breaks down ("non-positive p^H A p": every dam-break run did). The PPE matrix is weakly
     diagonally dominant with a positive diagonal (a_ii = sum of its pair coefficients, off-diagonals -a_ij over the
     unknown neighbours only: ctest pressure_ppe_matrix checks every row), so by Gershgorin every eigenvalue of
     D^-1 A lies in [0, 2]: lambda_max = 2 is a bound that always holds, and with it the preconditioner is positive
     definite on the whole spectrum (doc/performance.md). -->
<ParameterList name="mpsflow">
  <ParameterList name="Linear Solver">
    <Parameter name="Solver" type="string" value="CG"/>
    <ParameterList name="Solver Parameters">
      <Parameter name="Convergence Tolerance" type="double" value="1e-8"/>
      <Parameter name="Maximum Iterations" type="int" value="2000"/>
    </ParameterList>
    <Parameter name="Preconditioner" type="string" value="CHEBYSHEV"/>
    <ParameterList name="Preconditioner Parameters">
      <Parameter name="chebyshev: degree" type="int" value="2"/>
      <Parameter name="chebyshev: ratio eigenvalue" type="double" value="20.0"/>
      <Parameter name="chebyshev: max eigenvalue" type="double" value="2.0"/>
    </ParameterList>
  </ParameterList>
</ParameterList>
