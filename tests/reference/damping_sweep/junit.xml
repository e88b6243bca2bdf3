<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="32" failures="0">
  <testsuite name="damping_sweep" tests="32" failures="0">
    <testcase classname="damping_sweep" name="case_0000 (stiffness=1.000e5, damping=53.50, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0001 (stiffness=1.000e5, damping=72.87, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0002 (stiffness=1.000e5, damping=138.4, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0003 (stiffness=1.000e5, damping=78.35, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0004 (stiffness=1.000e5, damping=101.0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0005 (stiffness=1.000e5, damping=141.5, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0006 (stiffness=1.000e5, damping=51.30, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0007 (stiffness=1.000e5, damping=59.00, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0008 (stiffness=1.000e5, damping=95.67, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0009 (stiffness=1.000e5, damping=26.09, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0010 (stiffness=1.000e5, damping=28.61, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0011 (stiffness=1.000e5, damping=36.76, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0012 (stiffness=1.000e5, damping=13.93, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0013 (stiffness=1.000e5, damping=76.61, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0014 (stiffness=1.000e5, damping=116.0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0015 (stiffness=1.000e5, damping=142.3, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0016 (stiffness=1.000e5, damping=108.1, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0017 (stiffness=1.000e5, damping=116.0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0018 (stiffness=1.000e5, damping=134.6, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0019 (stiffness=1.000e5, damping=59.77, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0020 (stiffness=1.000e5, damping=91.14, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0021 (stiffness=1.000e5, damping=72.47, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0022 (stiffness=1.000e5, damping=27.03, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0023 (stiffness=1.000e5, damping=149.5, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0024 (stiffness=1.000e5, damping=89.11, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0025 (stiffness=1.000e5, damping=142.9, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0026 (stiffness=1.000e5, damping=108.4, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0027 (stiffness=1.000e5, damping=133.2, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0028 (stiffness=1.000e5, damping=3.925, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0029 (stiffness=1.000e5, damping=63.01, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0030 (stiffness=1.000e5, damping=63.56, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
    <testcase classname="damping_sweep" name="case_0031 (stiffness=1.000e5, damping=55.86, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0)"/>
  </testsuite>
</testsuites>
