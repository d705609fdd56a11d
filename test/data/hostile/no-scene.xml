<!-- A case without a Scene: must be refused, not run on default geometry (ctest input_rejects_missing_scene). -->
<ParameterList name="mpsflow">
  <Parameter name="Dimension" type="int" value="2"/>
</ParameterList>
