<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="1" failures="0">
  <testsuite name="paper_example" tests="1" failures="0">
    <testcase classname="paper_example" name="case_0000 (stiffness=1.000e5, damping=0, mass=0.05000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
  </testsuite>
</testsuites>
