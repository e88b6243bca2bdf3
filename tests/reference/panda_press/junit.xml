<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="16" failures="0">
  <testsuite name="panda_press" tests="16" failures="0">
    <testcase classname="panda_press" name="case_0000 (stiffness=1.520e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0001 (stiffness=93554, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0002 (stiffness=1.880e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0003 (stiffness=61179, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0004 (stiffness=82378, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0005 (stiffness=42852, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0006 (stiffness=1.375e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0007 (stiffness=58921, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0008 (stiffness=39700, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0009 (stiffness=88787, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0010 (stiffness=1.004e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0011 (stiffness=31600, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0012 (stiffness=2.657e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0013 (stiffness=53688, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0014 (stiffness=64805, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="panda_press" name="case_0015 (stiffness=1.783e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
  </testsuite>
</testsuites>
