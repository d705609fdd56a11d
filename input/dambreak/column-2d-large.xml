<!-- The 2D dam break's second size: a = 0.292 m (73 d0 at d0 = 4 mm), height 2a, tank 4a x 3a. t sqrt(g/a) = 10
     is t = 1.73 s. -->
<ParameterList name="mpsflow">
  <Parameter name="Case Name" type="string" value="column-2d-large"/>
  <ParameterList name="Scene">
    <ParameterList name="Tank">
      <Parameter name="Size" type="Array(double)" value="{1.168, 0.876}"/>
    </ParameterList>
    <ParameterList name="Water">
      <Parameter name="Upper Corner" type="Array(double)" value="{0.292, 0.584}"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Time">
    <Parameter name="End Time" type="double" value="1.73"/>
  </ParameterList>
  <ParameterList name="Output">
    <Parameter name="Directory" type="string" value="out/column-2d-large"/>
  </ParameterList>
</ParameterList>
