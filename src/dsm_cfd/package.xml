<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dsm_cfd</name>
  <version>0.1.0</version>
  <description>CFD pipeline (OpenFOAM v1912): the vehicle's resistance and yaw moment and the buoyancy modules' drag as coefficient tables for the simulator, with a mesh study.</description>
  <maintainer email="dsm@example.org">DSM simulator maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>dsm_sim</exec_depend>
  <!-- the parameter files are read with dsm_runtime.parameter_set, as the other verbs do -->
  <exec_depend>dsm_runtime</exec_depend>
  <exec_depend>dsm_bringup</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- OpenFOAM v1912 (Debian package `openfoam`) is run as a tool (blockMesh, snappyHexMesh,
       simpleFoam, SRFSimpleFoam, mpirun ...), not imported; without it only the pure
       numpy parts (STL, geometry, case files, reduction, tables, mesh study) work. -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
