// The simulated LiDAR: an R2000-class 360 deg scanner with per-beam timing.
#ifndef REFLO_SIM_SCANNER_MODEL_H_
#define REFLO_SIM_SCANNER_MODEL_H_

#include "reflo/common/status.h"
#include "reflo/core/pose2.h"

namespace reflo::sim {

enum class Rotation { kCounterClockwise, kClockwise };
enum class MixedPixels { kOff, kOn };

struct ScannerModel {
  int beams = 1440;                             // beams per revolution
  double rate_hz = 20.0;                        // revolutions per second
  Rotation rotation = Rotation::kCounterClockwise;  // R2000: counter-clockwise
  double angle_min = -kPi;                      // rad, angle of beam 0 (sensor frame)
  double max_range = 30.0;                      // m, no return beyond
  double min_range = 0.1;                       // m, no return closer
  double range_sigma = 0.005;                   // m, Gaussian range noise (R2000: up to 0.020)
  // Beam footprint width = exit_width + range * divergence; used for mixed pixels.
  double beam_exit_width = 0.003;               // m
  double beam_divergence = 0.001;               // rad, full angle
  MixedPixels mixed_pixels = MixedPixels::kOn;  // edge beams blend foreground and background
  // Reflector blooming (with mixed_pixels on): besides the core footprint
  // above, a share of the pulse's energy lies in a halo of this full width in
  // beam spacings (an angle, so the halo grows with range). A retro-reflector
  // returns so much more light than a wall that even the halo's share gives an
  // echo: 2-3 beams beside each cylinder edge then report ranges and
  // intensities between the reflector's and the background's, as a real R2000
  // does at reflector edges. 0: no halo (the core footprint only).
  double mixed_pixel_footprint_beams = 0.0;  // beam spacings, full width
  double mixed_pixel_halo_energy = 0.2;      // share of the pulse energy in the halo, [0, 1]

  // Dropped revolutions (a driver or link that loses a scan): a dropped
  // revolution is not emitted at all, the next scan is one period later. A drop
  // starts at a revolution with drop_probability; it is a burst of
  // 2..drop_burst_max revolutions (uniform) with drop_burst_probability, else
  // one revolution. Drawn from a random stream of their own (and not at all
  // when drop_probability is 0), so scenarios without drops keep their noise.
  double drop_probability = 0.0;        // per revolution, [0, 1); 0: never
  double drop_burst_probability = 0.0;  // share of drops that are bursts, [0, 1]
  int drop_burst_max = 1;               // revolutions, longest burst (>= 1)

  // Spin-rate error: the head really turns at rate_hz * (1 + rate_error), so
  // beams are cast at the true times and a scan's stamp is its true first-beam
  // time (the scanner's clock), while Scan::time_increment stays the nominal
  // time_increment() a driver reports from the rounded configured frequency.
  // A localizer that times beams by time_increment is then off by up to
  // rate_error * period() at the last beam (15 us for 3e-4 at 20 Hz).
  double rate_error = 0.0;  // relative; R2000: a few 1e-4

  // Intensities on the R2000 scale (12 bit, 32..4095).
  double intensity_min = 32.0;
  double intensity_max = 4095.0;
  // Retro-reflective cylinder: I = reflector_i0 * cos(incidence)^reflector_cos_exponent
  //                                 * (reflector_ref_range / range)^reflector_range_exponent.
  double reflector_i0 = 3600.0;          // at the reference range, normal incidence
  double reflector_ref_range = 5.0;      // m
  double reflector_range_exponent = 0.4;
  double reflector_cos_exponent = 1.0;
  // Diffuse surface: I = diffuse_i0 * reflectivity * cos(incidence) * (diffuse_ref_range / range)^diffuse_range_exponent,
  // capped at diffuse_i_cap (background stays well below reflectors).
  double diffuse_i0 = 700.0;
  double diffuse_ref_range = 2.0;        // m
  double diffuse_range_exponent = 0.5;
  double diffuse_i_cap = 600.0;
  // Retro-reflective strip (flat): bright with a flat incidence response.
  double strip_i0 = 3000.0;
  double strip_cos_exponent = 0.3;
  // Shiny metal: specular peak exp(-(incidence / metal_lobe)^2) on top of the diffuse return.
  double metal_i0 = 3800.0;
  double metal_lobe = 0.06;              // rad
  double intensity_rel_sigma = 0.03;     // multiplicative intensity noise (1-sigma)

  // Nominal beam spacing in time: what Scan::time_increment reports.
  double time_increment() const { return 1.0 / (rate_hz * beams); }  // s
  double angle_increment() const {                                   // rad, signed
    return (rotation == Rotation::kCounterClockwise ? 2.0 : -2.0) * kPi / beams;
  }
  double period() const { return 1.0 / rate_hz; }  // s, nominal
  // The head's true revolution period and beam spacing (rate_error applied;
  // exactly the nominal values when rate_error is 0).
  double true_period() const { return rate_error == 0.0 ? period() : 1.0 / (rate_hz * (1.0 + rate_error)); }
  double true_time_increment() const {
    return rate_error == 0.0 ? time_increment() : 1.0 / (rate_hz * (1.0 + rate_error) * beams);
  }
  Status Validate() const;
};

}  // namespace reflo::sim

#endif  // REFLO_SIM_SCANNER_MODEL_H_
