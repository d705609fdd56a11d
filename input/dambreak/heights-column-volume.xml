<!-- Overlay for spheric-test2.xml: the four water-height gauges again, as H1c..H4c, measured by the column
     volume (Probes/*/Height Method = column-volume: the fluid column's volume per unit area, one layer = d0)
     beside H1..H4 (the number density's first z below n0/2, which cannot see a film of one layer), so that
     one run gives both (doc/validation.md, "The water-height gauges and the thin front"). -->
<ParameterList name="mpsflow">
  <ParameterList name="Probes">
    <ParameterList name="H1c">
      <Parameter name="Type" type="string" value="water-height"/>
      <Parameter name="Height Method" type="string" value="column-volume"/>
      <Parameter name="Position" type="Array(double)" value="{0.496, 0.5, 0}"/>
      <Parameter name="Radius re/d0" type="double" value="2.1"/>
    </ParameterList>
    <ParameterList name="H2c">
      <Parameter name="Type" type="string" value="water-height"/>
      <Parameter name="Height Method" type="string" value="column-volume"/>
      <Parameter name="Position" type="Array(double)" value="{0.992, 0.5, 0}"/>
      <Parameter name="Radius re/d0" type="double" value="2.1"/>
    </ParameterList>
    <ParameterList name="H3c">
      <Parameter name="Type" type="string" value="water-height"/>
      <Parameter name="Height Method" type="string" value="column-volume"/>
      <Parameter name="Position" type="Array(double)" value="{1.488, 0.5, 0}"/>
      <Parameter name="Radius re/d0" type="double" value="2.1"/>
    </ParameterList>
    <ParameterList name="H4c">
      <Parameter name="Type" type="string" value="water-height"/>
      <Parameter name="Height Method" type="string" value="column-volume"/>
      <Parameter name="Position" type="Array(double)" value="{2.638, 0.5, 0}"/>
      <Parameter name="Radius re/d0" type="double" value="2.1"/>
    </ParameterList>
  </ParameterList>
</ParameterList>
