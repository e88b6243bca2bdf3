<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="16" failures="2">
  <testsuite name="sensor_imperfections" tests="16" failures="2">
    <testcase classname="sensor_imperfections" name="case_0000 (stiffness=99357, damping=20.47, mass=0.04575, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.04247, sensor_noise_std=0.03968, sensor_cutoff_hz=360.1)"/>
    <testcase classname="sensor_imperfections" name="case_0001 (stiffness=1.022e5, damping=19.28, mass=0.05051, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.01973, sensor_noise_std=0.09720, sensor_cutoff_hz=381.6)">
      <failure message="settle_time 7.217 s &gt; 6.777 s">settle_time 7.217 s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="sensor_imperfections" name="case_0002 (stiffness=97049, damping=20.76, mass=0.05357, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.1193, sensor_noise_std=9.130e-5, sensor_cutoff_hz=277.8)"/>
    <testcase classname="sensor_imperfections" name="case_0003 (stiffness=96024, damping=20.24, mass=0.05114, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.06613, sensor_noise_std=0.009718, sensor_cutoff_hz=373.2)"/>
    <testcase classname="sensor_imperfections" name="case_0004 (stiffness=1.087e5, damping=18.69, mass=0.05153, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.08428, sensor_noise_std=0.06328, sensor_cutoff_hz=206.8)"/>
    <testcase classname="sensor_imperfections" name="case_0005 (stiffness=99105, damping=19.51, mass=0.04735, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.1441, sensor_noise_std=0.009275, sensor_cutoff_hz=333.4)"/>
    <testcase classname="sensor_imperfections" name="case_0006 (stiffness=92991, damping=21.19, mass=0.05403, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.1293, sensor_noise_std=0.01811, sensor_cutoff_hz=296.6)"/>
    <testcase classname="sensor_imperfections" name="case_0007 (stiffness=98398, damping=18.46, mass=0.05088, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.2177, sensor_noise_std=0.02541, sensor_cutoff_hz=209.7)"/>
    <testcase classname="sensor_imperfections" name="case_0008 (stiffness=98399, damping=19.28, mass=0.05029, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.2701, sensor_noise_std=0.07671, sensor_cutoff_hz=306.3)"/>
    <testcase classname="sensor_imperfections" name="case_0009 (stiffness=1.016e5, damping=20.63, mass=0.04530, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.2553, sensor_noise_std=0.004089, sensor_cutoff_hz=206.5)"/>
    <testcase classname="sensor_imperfections" name="case_0010 (stiffness=1.016e5, damping=19.14, mass=0.05489, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.1019, sensor_noise_std=0.05271, sensor_cutoff_hz=345.9)"/>
    <testcase classname="sensor_imperfections" name="case_0011 (stiffness=91878, damping=18.34, mass=0.05184, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.1229, sensor_noise_std=0.03419, sensor_cutoff_hz=355.9)"/>
    <testcase classname="sensor_imperfections" name="case_0012 (stiffness=94024, damping=19.23, mass=0.05067, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.2385, sensor_noise_std=0.01354, sensor_cutoff_hz=225.0)"/>
    <testcase classname="sensor_imperfections" name="case_0013 (stiffness=1.062e5, damping=21.25, mass=0.05192, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.2478, sensor_noise_std=0.08928, sensor_cutoff_hz=255.5)"/>
    <testcase classname="sensor_imperfections" name="case_0014 (stiffness=1.071e5, damping=19.73, mass=0.05176, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.1002, sensor_noise_std=0.03669, sensor_cutoff_hz=156.0)"/>
    <testcase classname="sensor_imperfections" name="case_0015 (stiffness=93825, damping=21.21, mass=0.05484, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0.2004, sensor_noise_std=0.07135, sensor_cutoff_hz=351.9)">
      <failure message="settle_time 6.802 s &gt; 6.777 s">settle_time 6.802 s &gt; 6.777 s</failure>
    </testcase>
  </testsuite>
</testsuites>
