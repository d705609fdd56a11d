<!-- Scheme overlay: the paper's CMPS-HS-HL with the gradient radius in the window where a particle lattice under
     CMPS's repulsive pair forces is stable in shear (re = 1.45 d0; doc/theory.md) and the collision model (at
     negative pressures pairs attract). The tank cases' default: the scheme that holds still water there
     (doc/validation.md, "Still water"). -->
<ParameterList name="mpsflow">
  <ParameterList name="Scheme">
    <Parameter name="Gradient" type="string" value="CMPS"/>
    <Parameter name="Laplacian" type="string" value="HL"/>
    <Parameter name="Source" type="string" value="HS"/>
    <Parameter name="Gradient re/d0" type="double" value="1.45"/>
    <ParameterList name="Collision">
      <Parameter name="Enabled" type="bool" value="true"/>
    </ParameterList>
  </ParameterList>
</ParameterList>
