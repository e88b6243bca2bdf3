<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="1" failures="1">
  <testsuite name="slow_controller" tests="1" failures="1">
    <testcase classname="slow_controller" name="case_0000 (stiffness=1.000e5, damping=0, mass=0.05000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 18.30 N &gt; 2.676 N; settle_time inf s &gt; 6.777 s">force_rms 18.30 N &gt; 2.676 N; settle_time inf s &gt; 6.777 s</failure>
    </testcase>
  </testsuite>
</testsuites>
