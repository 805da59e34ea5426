# reflo-scenario 1
name: corridor_1.4
seed: 1
description: "Paper Sec. 3.2 (speed). Straight corridor (the SORLA experiment map, 4 init + 8 navigation reflectors in two rows 3.5 m apart), from rest, ramp to 1.4 m/s, cruise, stop; LiDAR 0.30 m ahead of the vehicle origin."
start_stamp: 1700000000.000000
last_stamp: 1700000000.999965
scans: 20
scanner: {beams: 1440, rate_hz: 20, counter_clockwise: true, max_range: 30, min_range: 0.1, range_sigma: 0.005, mixed_pixels: true}
true_mount: {x: 0.300000, y: 0.000000, yaw: 0.000000000}
nominal_mount: {x: 0.300000, y: 0.000000, yaw: 0.000000000}
odometry: {rate_hz: 50, v_sigma: 0.005, omega_sigma: 0.002, v_scale_error: 0.01, omega_scale_error: 0, omega_bias: 0}
world: {reflectors: 12, walls: 24, pillars: 0, spurious: 0}
parameters:
  seed: 1
  speed: 1.4
  duration_s: 23.9642857
