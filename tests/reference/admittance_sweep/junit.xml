<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="16" failures="0">
  <testsuite name="admittance_sweep" tests="16" failures="0">
    <testcase classname="admittance_sweep" name="case_0000 (stiffness=52171, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0001 (stiffness=9.727e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0002 (stiffness=85937, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0003 (stiffness=56701, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0004 (stiffness=9.622e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0005 (stiffness=3.365e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0006 (stiffness=1.090e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0007 (stiffness=3.516e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0008 (stiffness=9.391e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0009 (stiffness=2.427e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0010 (stiffness=4.681e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0011 (stiffness=1.848e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0012 (stiffness=74568, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0013 (stiffness=55530, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0014 (stiffness=7.805e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="admittance_sweep" name="case_0015 (stiffness=9.317e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
  </testsuite>
</testsuites>
