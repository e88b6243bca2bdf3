<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="64" failures="15">
  <testsuite name="stiffness_sweep_wide" tests="64" failures="15">
    <testcase classname="stiffness_sweep_wide" name="case_0000 (stiffness=20682, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 2.121 N &gt; 1.941 N; settle_time 7.418 s &gt; 6.777 s">force_rms 2.121 N &gt; 1.941 N; settle_time 7.418 s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0001 (stiffness=9.643e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0002 (stiffness=39834, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0003 (stiffness=23072, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="settle_time 6.848 s &gt; 6.777 s">settle_time 6.848 s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0004 (stiffness=9.507e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0005 (stiffness=2.392e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0006 (stiffness=54453, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0007 (stiffness=2.534e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0008 (stiffness=9.207e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0009 (stiffness=1.558e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0010 (stiffness=3.691e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0011 (stiffness=1.089e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0012 (stiffness=33061, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0013 (stiffness=22448, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 1.955 N &gt; 1.941 N; settle_time 6.986 s &gt; 6.777 s">force_rms 1.955 N &gt; 1.941 N; settle_time 6.986 s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0014 (stiffness=7.222e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0015 (stiffness=9.113e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0016 (stiffness=5.220e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0017 (stiffness=5.145e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0018 (stiffness=2.931e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0019 (stiffness=37142, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0020 (stiffness=2.113e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0021 (stiffness=11697, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 3.485 N &gt; 1.941 N; steady_state 1.025 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s">force_rms 3.485 N &gt; 1.941 N; steady_state 1.025 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0022 (stiffness=2.735e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0023 (stiffness=88994, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0024 (stiffness=18132, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 2.404 N &gt; 1.941 N; steady_state 0.2690 N &gt; 0.2 N; settle_time 8.169 s &gt; 6.777 s">force_rms 2.404 N &gt; 1.941 N; steady_state 0.2690 N &gt; 0.2 N; settle_time 8.169 s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0025 (stiffness=16195, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 2.664 N &gt; 1.941 N; steady_state 0.4137 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s">force_rms 2.664 N &gt; 1.941 N; steady_state 0.4137 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0026 (stiffness=4.534e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0027 (stiffness=31026, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0028 (stiffness=8.015e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0029 (stiffness=1.731e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0030 (stiffness=17179, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 2.527 N &gt; 1.941 N; steady_state 0.3341 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s">force_rms 2.527 N &gt; 1.941 N; steady_state 0.3341 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0031 (stiffness=23355, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="settle_time 6.787 s &gt; 6.777 s">settle_time 6.787 s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0032 (stiffness=6.621e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0033 (stiffness=1.546e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0034 (stiffness=2.564e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0035 (stiffness=22031, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 1.993 N &gt; 1.941 N; settle_time 7.083 s &gt; 6.777 s">force_rms 1.993 N &gt; 1.941 N; settle_time 7.083 s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0036 (stiffness=8.164e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0037 (stiffness=92456, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0038 (stiffness=1.148e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0039 (stiffness=96674, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0040 (stiffness=43299, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0041 (stiffness=87904, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0042 (stiffness=2.178e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0043 (stiffness=46024, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0044 (stiffness=10688, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 3.729 N &gt; 1.941 N; steady_state 1.246 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s">force_rms 3.729 N &gt; 1.941 N; steady_state 1.246 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0045 (stiffness=3.629e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0046 (stiffness=9.216e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0047 (stiffness=16785, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 2.580 N &gt; 1.941 N; steady_state 0.3643 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s">force_rms 2.580 N &gt; 1.941 N; steady_state 0.3643 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0048 (stiffness=11299, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 3.578 N &gt; 1.941 N; steady_state 1.107 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s">force_rms 3.578 N &gt; 1.941 N; steady_state 1.107 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0049 (stiffness=7.350e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0050 (stiffness=11317, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 3.574 N &gt; 1.941 N; steady_state 1.103 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s">force_rms 3.574 N &gt; 1.941 N; steady_state 1.103 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0051 (stiffness=58152, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0052 (stiffness=48044, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0053 (stiffness=5.545e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0054 (stiffness=2.871e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0055 (stiffness=98503, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0056 (stiffness=30640, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0057 (stiffness=18130, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 2.405 N &gt; 1.941 N; steady_state 0.2692 N &gt; 0.2 N; settle_time 8.170 s &gt; 6.777 s">force_rms 2.405 N &gt; 1.941 N; steady_state 0.2692 N &gt; 0.2 N; settle_time 8.170 s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0058 (stiffness=10720, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)">
      <failure message="force_rms 3.720 N &gt; 1.941 N; steady_state 1.238 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s">force_rms 3.720 N &gt; 1.941 N; steady_state 1.238 N &gt; 0.2 N; settle_time inf s &gt; 6.777 s</failure>
    </testcase>
    <testcase classname="stiffness_sweep_wide" name="case_0059 (stiffness=8.577e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0060 (stiffness=9.209e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0061 (stiffness=1.072e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0062 (stiffness=71738, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
    <testcase classname="stiffness_sweep_wide" name="case_0063 (stiffness=2.413e5, damping=0, mass=0.1000, friction=0, surface_offset=0, surface_tilt=0, mass_error=0, force_gain_error=0, sensor_bias=0, sensor_noise_std=0, sensor_cutoff_hz=inf)"/>
  </testsuite>
</testsuites>
