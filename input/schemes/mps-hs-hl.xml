<!-- Scheme overlay: the standard (Koshizuka-Oka) pressure gradient with the HS source and the HL Laplacian.
     Not one of the paper's schemes: the stable variant in our runs (doc/validation.md). -->
<ParameterList name="mpsflow">
  <ParameterList name="Scheme">
    <Parameter name="Gradient" type="string" value="standard"/>
    <Parameter name="Laplacian" type="string" value="HL"/>
    <Parameter name="Source" type="string" value="HS"/>
    <!-- the gradient radius and the collision model belong to the scheme, so that a case's own choice
         (the tank cases' lattice-stable radius) does not leak into it -->
    <Parameter name="Gradient re/d0" type="double" value="2.1"/>
    <ParameterList name="Collision">
      <Parameter name="Enabled" type="bool" value="false"/>
    </ParameterList>
  </ParameterList>
</ParameterList>
