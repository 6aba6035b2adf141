<?xml version="1.0" encoding="UTF-8"?>
<!-- the welds of lap_joint_welds.csv as an xMCF 3.1 connection file (ISO/PAS 8329), in metres,
     with a seam weld that is not used -->
<xmcf xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="xmcf_3_1_1.xsd">
  <version>3.1.1</version>
  <units length="m" angle="deg" mass="kg" force="N" time="s"/>
  <date>2026-12-13</date>
  <connection_group id="1">
    <connected_to>
      <part index="1" pid="1"/>
      <part index="2" pid="2"/>
    </connected_to>
    <connection_list>
      <connection_0d ident="S1">
        <loc>0.185 0.020 0.00075</loc>
        <spotweld diameter="0.006" technology="resistance"/>
      </connection_0d>
      <connection_0d ident="S2">
        <spotweld diameter="0.006"/>
        <loc>0.185 0.040 0.00075</loc>
      </connection_0d>
      <connection_0d label="S3">
        <loc>0.185 0.060 0.00075</loc>
        <spotweld diameter="0.006"/>
        <appdata/>
      </connection_0d>
      <connection_0d ident="S4" quality_control="A">
        <loc>0.185 0.080 0.00075</loc>
        <rivet shaft_diameter="0.006"><self_piercing/></rivet>
      </connection_0d>
      <connection_1d ident="SEAM1">
        <loc_list><loc>0.175 0.005 0.00075</loc><loc>0.175 0.095 0.00075</loc></loc_list>
        <seamweld><overlap_weld/></seamweld>
      </connection_1d>
    </connection_list>
  </connection_group>
</xmcf>
