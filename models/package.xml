<?xml version="1.0"?>
<package format="2">
  <name>exo_drake_models</name>
  <version>0.1.0</version>
  <description>Robot descriptions for exo_drake, loaded as package://exo_drake_models/...</description>
  <maintainer email="exo_drake@example.invalid">exo_drake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
