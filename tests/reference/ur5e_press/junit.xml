<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="16" failures="0">
  <testsuite name="ur5e_press" tests="16" failures="0">
    <testcase classname="ur5e_press" name="case_0000 (stiffness=1.259e5, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0001 (stiffness=1.588e5, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0002 (stiffness=66364, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0003 (stiffness=1.056e5, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0004 (stiffness=2.190e5, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0005 (stiffness=48317, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0006 (stiffness=33308, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0007 (stiffness=41084, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0008 (stiffness=1.556e5, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0009 (stiffness=1.437e5, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0010 (stiffness=74553, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0011 (stiffness=68509, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0012 (stiffness=48667, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0013 (stiffness=34399, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0014 (stiffness=61852, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="ur5e_press" name="case_0015 (stiffness=76765, damping=20.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0.05000, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
  </testsuite>
</testsuites>
