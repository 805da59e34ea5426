#include "reflo/sim/scanner_model.h"

#include <cmath>
#include <string>

namespace reflo::sim {
namespace {

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }
bool NonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

Status ScannerModel::Validate() const {
  if (beams < 3 || beams > 100000) return Status::InvalidInput("scanner: beams must be in 3..100000");
  if (!Positive(rate_hz) || rate_hz > 1000.0) return Status::InvalidInput("scanner: rate_hz must be in (0, 1000]");
  if (!std::isfinite(angle_min)) return Status::InvalidInput("scanner: angle_min is not finite");
  if (!Positive(max_range)) return Status::InvalidInput("scanner: max_range must be > 0 m");
  if (!NonNegative(min_range) || min_range >= max_range) {
    return Status::InvalidInput("scanner: min_range must be in [0, max_range)");
  }
  if (!NonNegative(range_sigma)) return Status::InvalidInput("scanner: range_sigma must be >= 0 m");
  if (!NonNegative(beam_exit_width) || !NonNegative(beam_divergence)) {
    return Status::InvalidInput("scanner: beam_exit_width and beam_divergence must be >= 0");
  }
  if (!Positive(intensity_max) || !NonNegative(intensity_min) || intensity_min >= intensity_max) {
    return Status::InvalidInput("scanner: need 0 <= intensity_min < intensity_max");
  }
  for (double v : {reflector_i0, reflector_ref_range, diffuse_i0, diffuse_ref_range, strip_i0, metal_i0, metal_lobe}) {
    if (!Positive(v)) return Status::InvalidInput("scanner: intensity law constants must be > 0");
  }
  for (double v : {reflector_range_exponent, reflector_cos_exponent, diffuse_range_exponent, diffuse_i_cap,
                   strip_cos_exponent, intensity_rel_sigma}) {
    if (!NonNegative(v)) return Status::InvalidInput("scanner: intensity exponents and noise must be >= 0");
  }
  if (!NonNegative(mixed_pixel_footprint_beams) || mixed_pixel_footprint_beams > 50.0) {
    return Status::InvalidInput("scanner: mixed_pixel_footprint_beams must be in [0, 50] beams");
  }
  if (!NonNegative(mixed_pixel_halo_energy) || mixed_pixel_halo_energy > 1.0) {
    return Status::InvalidInput("scanner: mixed_pixel_halo_energy must be in [0, 1]");
  }
  if (!NonNegative(drop_probability) || drop_probability >= 1.0) {
    return Status::InvalidInput("scanner: drop_probability must be in [0, 1)");
  }
  if (!NonNegative(drop_burst_probability) || drop_burst_probability > 1.0) {
    return Status::InvalidInput("scanner: drop_burst_probability must be in [0, 1]");
  }
  if (drop_burst_max < 1 || drop_burst_max > 1000) {
    return Status::InvalidInput("scanner: drop_burst_max must be in 1..1000 revolutions");
  }
  if (!std::isfinite(rate_error) || std::abs(rate_error) >= 0.01) {
    return Status::InvalidInput("scanner: rate_error must be in (-0.01, 0.01)");
  }
  return Status::Ok();
}

}  // namespace reflo::sim
