<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="32" failures="0">
  <testsuite name="surface_position" tests="32" failures="0">
    <testcase classname="surface_position" name="case_0000 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002988, surface_tilt=0.006577, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0001 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002680, surface_tilt=0.03260, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0002 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.004881, surface_tilt=0.01836, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0003 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.002771, surface_tilt=-0.006706, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0004 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.003550, surface_tilt=0.04985, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0005 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002018, surface_tilt=-0.03299, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0006 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.003639, surface_tilt=-0.01847, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0007 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.003829, surface_tilt=-0.06208, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0008 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.003379, surface_tilt=-0.03454, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0009 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.003630, surface_tilt=-8.474e-4, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0010 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.002033, surface_tilt=-0.07218, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0011 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002042, surface_tilt=-0.01510, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0012 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002307, surface_tilt=0.01461, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0013 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002660, surface_tilt=0.06510, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0014 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.002796, surface_tilt=-0.01195, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0015 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=5.270e-4, surface_tilt=0.01915, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0016 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002693, surface_tilt=-0.06006, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0017 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.001571, surface_tilt=0.001563, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0018 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002477, surface_tilt=-0.02544, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0019 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002066, surface_tilt=-0.02399, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0020 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=5.132e-4, surface_tilt=0.05481, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0021 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.001555, surface_tilt=0.01735, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0022 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.001739, surface_tilt=0.01022, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0023 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.002856, surface_tilt=0.006331, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0024 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.004052, surface_tilt=-0.003674, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0025 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.001530, surface_tilt=0.05476, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0026 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002719, surface_tilt=0.01510, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0027 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.001897, surface_tilt=-0.002064, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0028 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.004670, surface_tilt=0.01599, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0029 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=-0.002982, surface_tilt=0.003715, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0030 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=4.828e-4, surface_tilt=-0.01186, mass_error=0, force_gain_error=0)"/>
    <testcase classname="surface_position" name="case_0031 (stiffness=1.000e5, damping=0, mass=0.1000, friction=0.3000, surface_offset=0.003136, surface_tilt=-0.02593, mass_error=0, force_gain_error=0)"/>
  </testsuite>
</testsuites>
