// Renders the refinement report as one self-contained HTML page.
#include "reflo/refine/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace reflo::refine {

namespace {

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

struct Stats {
  int n = 0;
  double mean = 0.0, rms = 0.0, max = 0.0;
};

Stats Summarize(const std::vector<double>& v) {
  Stats s;
  for (double x : v) {
    if (!std::isfinite(x)) continue;
    ++s.n;
    s.mean += x;
    s.rms += x * x;
    s.max = std::max(s.max, x);
  }
  if (s.n > 0) {
    s.mean /= s.n;
    s.rms = std::sqrt(s.rms / s.n);
  }
  return s;
}

// The map before (grey) and after (blue) with magnified displacement arrows
// and the keyframe trajectory.
std::string MapSvg(const ReportInputs& in) {
  const RefineResult& r = *in.result;
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  auto grow = [&](const Eigen::Vector2d& p) {
    xmin = std::min(xmin, p.x()), xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y()), ymax = std::max(ymax, p.y());
  };
  for (const auto& e : r.reflectors) grow(e.nominal), grow(e.refined);
  for (const auto& n : r.new_reflectors) grow(n.position);
  for (const auto& p : r.keyframe_poses) grow(p.translation());
  if (xmin > xmax) return "<p>no map</p>";
  const double extent = std::max({xmax - xmin, ymax - ymin, 1.0});
  const double width = 900.0, margin = 40.0;
  const double scale = (width - 2 * margin) / extent;
  const double height = (ymax - ymin) * scale + 2 * margin;
  auto sx = [&](double x) { return margin + (x - xmin) * scale; };
  auto sy = [&](double y) { return height - margin - (y - ymin) * scale; };
  double max_shift = 0.0;
  for (const auto& e : r.reflectors) max_shift = std::max(max_shift, (e.refined - e.nominal).norm());
  // The largest arrow is drawn 4 % of the map's extent long.
  double magnify = max_shift > 0.0 ? 0.04 * extent / max_shift : 1.0;
  magnify = std::max(1.0, std::pow(10.0, std::floor(std::log10(magnify))));
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width << "' height='" << height
    << "' viewBox='0 0 " << width << " " << height << "' style='background:#fafafa;border:1px solid #ccc'>\n"
    << "<defs><marker id='ah' markerWidth='8' markerHeight='8' refX='6' refY='3' orient='auto'>"
       "<path d='M0,0 L6,3 L0,6 z' fill='#c0392b'/></marker></defs>\n";
  // Trajectory.
  o << "<polyline fill='none' stroke='#9bb' stroke-width='1' points='";
  const size_t step = std::max<size_t>(1, r.keyframe_poses.size() / 3000);
  for (size_t i = 0; i < r.keyframe_poses.size(); i += step) {
    o << Fmt("%.1f", sx(r.keyframe_poses[i].x)) << "," << Fmt("%.1f", sy(r.keyframe_poses[i].y)) << " ";
  }
  o << "'/>\n";
  for (const auto& e : r.reflectors) {
    o << "<circle cx='" << Fmt("%.1f", sx(e.nominal.x())) << "' cy='" << Fmt("%.1f", sy(e.nominal.y()))
      << "' r='4' fill='none' stroke='#888'/>";
    const char* colour = e.state == ReflectorState::kRefined ? "#2471a3"
                         : e.state == ReflectorState::kFixed ? "#1e8449"
                                                             : "#aaa";
    o << "<circle cx='" << Fmt("%.1f", sx(e.refined.x())) << "' cy='" << Fmt("%.1f", sy(e.refined.y()))
      << "' r='2.5' fill='" << colour << "'><title>" << e.id << ": shift "
      << Fmt("%.1f", 1000.0 * (e.refined - e.nominal).norm()) << " mm</title></circle>";
    const Eigen::Vector2d tip = e.nominal + magnify * (e.refined - e.nominal);
    if ((e.refined - e.nominal).norm() * magnify * scale > 2.0) {
      o << "<line x1='" << Fmt("%.1f", sx(e.nominal.x())) << "' y1='" << Fmt("%.1f", sy(e.nominal.y()))
        << "' x2='" << Fmt("%.1f", sx(tip.x())) << "' y2='" << Fmt("%.1f", sy(tip.y()))
        << "' stroke='#c0392b' stroke-width='1.5' marker-end='url(#ah)'/>";
    }
    o << "<text x='" << Fmt("%.1f", sx(e.nominal.x()) + 5) << "' y='" << Fmt("%.1f", sy(e.nominal.y()) - 5)
      << "' font-size='9' fill='#555'>" << e.id << "</text>\n";
  }
  for (const auto& n : r.new_reflectors) {
    o << "<rect x='" << Fmt("%.1f", sx(n.position.x()) - 4) << "' y='" << Fmt("%.1f", sy(n.position.y()) - 4)
      << "' width='8' height='8' fill='none' stroke='#e67e22' stroke-width='2'><title>unmapped, "
      << n.detections << " detections</title></rect>\n";
  }
  // Scale bar and legend.
  const double bar = std::pow(10.0, std::floor(std::log10(extent / 4.0)));
  o << "<line x1='" << margin << "' y1='" << height - 15 << "' x2='" << margin + bar * scale << "' y2='"
    << height - 15 << "' stroke='#000' stroke-width='2'/><text x='" << margin + bar * scale + 5 << "' y='"
    << height - 11 << "' font-size='11'>" << Fmt("%g", bar) << " m</text>";
  o << "<text x='" << margin + bar * scale + 60 << "' y='" << height - 11 << "' font-size='11'>"
    << "grey ring: nominal, dot: refined (blue refined, green fixed, grey kept), orange square: unmapped; "
    << "red arrows: shift &#215;" << Fmt("%g", magnify) << " (largest " << Fmt("%.1f", 1000.0 * max_shift)
    << " mm)</text>\n</svg>\n";
  return o.str();
}

// Two overlaid histograms of residual norms (mm).
std::string HistogramSvg(const std::vector<double>& before, const std::vector<double>& after) {
  std::vector<double> all = before;
  all.insert(all.end(), after.begin(), after.end());
  if (all.empty()) return "<p>no residuals</p>";
  std::sort(all.begin(), all.end());
  const double top = std::max(all[static_cast<size_t>(0.99 * (all.size() - 1))] * 1000.0, 1.0);
  const int bins = 40;
  auto count = [&](const std::vector<double>& v) {
    std::vector<double> c(bins, 0.0);
    for (double x : v) c[std::min(bins - 1, static_cast<int>(x * 1000.0 / top * bins))] += 1.0;
    for (double& x : c) x /= std::max<size_t>(1, v.size());
    return c;
  };
  const auto cb = count(before), ca = count(after);
  const double peak = std::max(*std::max_element(cb.begin(), cb.end()), *std::max_element(ca.begin(), ca.end()));
  const double w = 640, h = 220, m = 35;
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h << "'>";
  const double bw = (w - 2 * m) / bins;
  for (int i = 0; i < bins; ++i) {
    const double hb = cb[i] / peak * (h - 2 * m), ha = ca[i] / peak * (h - 2 * m);
    o << "<rect x='" << Fmt("%.1f", m + i * bw) << "' y='" << Fmt("%.1f", h - m - hb) << "' width='"
      << Fmt("%.1f", bw * 0.5) << "' height='" << Fmt("%.1f", hb) << "' fill='#999'/>";
    o << "<rect x='" << Fmt("%.1f", m + i * bw + bw * 0.5) << "' y='" << Fmt("%.1f", h - m - ha) << "' width='"
      << Fmt("%.1f", bw * 0.5) << "' height='" << Fmt("%.1f", ha) << "' fill='#2471a3'/>";
  }
  for (int t = 0; t <= 4; ++t) {
    o << "<text x='" << Fmt("%.1f", m + t * (w - 2 * m) / 4) << "' y='" << h - m + 14
      << "' font-size='10' text-anchor='middle'>" << Fmt("%.1f", top * t / 4) << "</text>";
  }
  o << "<text x='" << w / 2 << "' y='" << h - 4 << "' font-size='11' text-anchor='middle'>residual, mm "
    << "(grey: input map and mount, blue: refined; share of observations)</text></svg>\n";
  return o.str();
}

// Per-scan series of one drive, nominal (grey) and refined (blue), in mm.
std::string SeriesSvg(const std::vector<double>& a, const std::vector<double>& b, const std::string& what) {
  const size_t n = std::max(a.size(), b.size());
  if (n == 0) return "";
  double top = 0.0;
  for (double x : a) if (std::isfinite(x)) top = std::max(top, x);
  for (double x : b) if (std::isfinite(x)) top = std::max(top, x);
  top = std::max(top * 1000.0, 0.1);
  const double w = 900, h = 200, m = 35;
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h << "'>";
  auto line = [&](const std::vector<double>& v, const char* colour) {
    o << "<polyline fill='none' stroke='" << colour << "' stroke-width='1' points='";
    const size_t step = std::max<size_t>(1, v.size() / 1500);
    for (size_t i = 0; i < v.size(); i += step) {
      if (!std::isfinite(v[i])) continue;
      o << Fmt("%.1f", m + (w - 2 * m) * i / std::max<size_t>(1, n - 1)) << ","
        << Fmt("%.1f", h - m - (h - 2 * m) * v[i] * 1000.0 / top) << " ";
    }
    o << "'/>";
  };
  line(a, "#999");
  line(b, "#2471a3");
  o << "<text x='4' y='" << m << "' font-size='10'>" << Fmt("%.2f", top) << " mm</text>"
    << "<text x='" << w / 2 << "' y='" << h - 8 << "' font-size='11' text-anchor='middle'>" << Escape(what)
    << " per scan (grey: nominal map and mount, blue: refined)</text></svg>\n";
  return o.str();
}

}  // namespace

double FiniteMean(const std::vector<double>& v) {
  const Stats s = Summarize(v);
  return s.n > 0 ? s.mean : std::numeric_limits<double>::quiet_NaN();
}

std::string RenderReportHtml(const ReportInputs& in) {
  const RefineResult& r = *in.result;
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>reflo refine report</title>\n<style>"
       "body{font-family:sans-serif;margin:24px;color:#222}table{border-collapse:collapse;font-size:12px}"
       "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#eee}"
       ".warn{color:#a04000}.ok{color:#1e8449}h2{border-bottom:1px solid #ccc}</style></head><body>\n";
  o << "<h1>reflo refine report</h1>\n<p>Inputs: ";
  for (const auto& f : in.input_files) o << "<code>" << Escape(f) << "</code> ";
  o << "</p>\n";
  if (in.data != nullptr) {
    o << "<p>" << in.data->scans_processed << " scans processed, " << in.data->scans_localized << " localized, "
      << in.data->keyframes.size() << " keyframes, " << in.data->observations.size() << " detections; "
      << Fmt("%.1f", in.elapsed_s) << " s.</p>\n";
  }
  o << "<h2>Warnings</h2>\n";
  if (r.warnings.empty()) o << "<p class='ok'>none</p>\n";
  else {
    o << "<ul>";
    for (const auto& w : r.warnings) o << "<li class='warn'>" << Escape(w) << "</li>";
    o << "</ul>\n";
  }

  o << "<h2>LiDAR mount</h2>\n<table><tr><th>component</th><th>input</th><th>refined</th><th>1-sigma</th>"
       "<th>state</th></tr>\n";
  const double in_v[3] = {in.nominal_mount.T_vehicle_lidar.x, in.nominal_mount.T_vehicle_lidar.y,
                          in.nominal_mount.T_vehicle_lidar.theta};
  const double out_v[3] = {r.mount.T_vehicle_lidar.x, r.mount.T_vehicle_lidar.y, r.mount.T_vehicle_lidar.theta};
  const char* names[3] = {"x (m)", "y (m)", "yaw (deg)"};
  for (int c = 0; c < 3; ++c) {
    const double k = c == 2 ? 180.0 / kPi : 1.0;
    o << "<tr><td>" << names[c] << "</td><td>" << Fmt("%.4f", in_v[c] * k) << "</td><td>"
      << Fmt("%.4f", out_v[c] * k) << "</td><td>"
      << (r.mount_state[c] == MountComponentState::kEstimated ? Fmt("%.4f", r.mount.sigma(c) * k)
                                                             : "(prior " + Fmt("%.4f", r.mount.sigma(c) * k) + ")")
      << "</td><td style='text-align:left'>" << ToString(r.mount_state[c])
      << (r.mount_reason[c].empty() ? "" : ": " + Escape(r.mount_reason[c])) << "</td></tr>\n";
  }
  o << "</table>\n";

  o << "<h2>Map before and after</h2>\n" << MapSvg(in);

  o << "<h2>Residuals</h2>\n<p>RMS with the input map and mount (poses solved): "
    << Fmt("%.2f", r.rms_before * 1000.0) << " mm; refined: " << Fmt("%.2f", r.rms_after * 1000.0)
    << " mm. Noise after rescaling: range " << Fmt("%.2f", r.range_sigma * 1000.0) << " mm, bearing "
    << Fmt("%.4f", RadToDeg(r.bearing_sigma)) << " deg; reduced chi2 " << Fmt("%.2f", r.reduced_chi2) << ".</p>\n"
    << HistogramSvg(r.residuals_before, r.residuals_after);

  o << "<h2>Localization (SVD pose) with the nominal vs the refined map and mount</h2>\n";
  if (in.drives.empty()) o << "<p>not computed</p>\n";
  for (const auto& d : in.drives) {
    const Stats rn = Summarize(d.rms_nominal), rr = Summarize(d.rms_refined);
    o << "<h3>" << Escape(d.label) << "</h3>\n<table><tr><th></th><th>scans localized</th><th>mean</th><th>RMS</th>"
         "<th>max</th></tr>\n";
    auto row = [&](const char* label, const Stats& s) {
      o << "<tr><td style='text-align:left'>" << label << "</td><td>" << s.n << "</td><td>"
        << Fmt("%.2f", s.mean * 1000) << "</td><td>" << Fmt("%.2f", s.rms * 1000) << "</td><td>"
        << Fmt("%.2f", s.max * 1000) << "</td></tr>\n";
    };
    if (d.has_truth) {
      row("position error vs truth, nominal (mm)", Summarize(d.error_nominal));
      row("position error vs truth, refined (mm)", Summarize(d.error_refined));
    }
    row("per-scan residual RMS, nominal (mm)", rn);
    row("per-scan residual RMS, refined (mm)", rr);
    o << "</table>\n";
    if (d.has_truth) o << SeriesSvg(d.error_nominal, d.error_refined, "position error vs truth");
    o << SeriesSvg(d.rms_nominal, d.rms_refined, "residual RMS");
  }

  o << "<h2>Reflectors</h2>\n<table><tr><th>id</th><th>nominal x</th><th>nominal y</th><th>refined x</th>"
       "<th>refined y</th><th>shift (mm)</th><th>sigma major, absolute (mm)</th><th>sigma major, relative (mm)</th><th>seen</th><th>outliers</th>"
       "<th>state</th></tr>\n";
  for (const auto& e : r.reflectors) {
    auto major = [&](const Eigen::Matrix2d& c) {
      if (!e.has_covariance) return std::numeric_limits<double>::quiet_NaN();
      const double a = c(0, 0), b = c(0, 1), d = c(1, 1);
      return std::sqrt(std::max(0.0, 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + b * b)));
    };
    const double sigma = major(e.covariance), sigma_rel = major(e.relative_covariance);
    o << "<tr><td>" << e.id << "</td><td>" << Fmt("%.4f", e.nominal.x()) << "</td><td>" << Fmt("%.4f", e.nominal.y())
      << "</td><td>" << Fmt("%.4f", e.refined.x()) << "</td><td>" << Fmt("%.4f", e.refined.y()) << "</td><td>"
      << Fmt("%.1f", 1000.0 * (e.refined - e.nominal).norm()) << "</td><td>"
      << (std::isfinite(sigma) ? Fmt("%.2f", sigma * 1000.0) : "-") << "</td><td>"
      << (std::isfinite(sigma_rel) ? Fmt("%.2f", sigma_rel * 1000.0) : "-") << "</td><td>" << e.observations << "</td><td>"
      << e.outliers << "</td><td style='text-align:left'>" << ToString(e.state) << "</td></tr>\n";
  }
  o << "</table>\n<p>Absolute sigma includes the uncertainty of the map frame itself (the gauge: --fixed "
       "reflectors, or the installation-tolerance prior); relative sigma is the reflector's own, given the rest "
       "of the map.</p>\n";
  if (!r.new_reflectors.empty()) {
    o << "<h3>Reflectors seen but not in the map</h3>\n<table><tr><th>id</th><th>x</th><th>y</th>"
         "<th>detections</th><th>spread (mm)</th></tr>\n";
    for (const auto& n : r.new_reflectors) {
      o << "<tr><td>" << n.id << "</td><td>" << Fmt("%.4f", n.position.x()) << "</td><td>"
        << Fmt("%.4f", n.position.y()) << "</td><td>" << n.detections << "</td><td>" << Fmt("%.1f", n.spread * 1000)
        << "</td></tr>\n";
    }
    o << "</table>\n";
  }
  o << "<h2>Solver rounds</h2>\n<table><tr><th>solve</th><th>Huber scale (sigma)</th><th>observations</th>"
       "<th>iterations</th><th>initial cost</th><th>final cost</th><th>associations changed</th></tr>\n";
  for (size_t i = 0; i < r.rounds.size(); ++i) {
    const auto& s = r.rounds[i];
    const std::string label = s.label.empty() ? std::to_string(i + 1) : s.label;
    o << "<tr><td>" << Escape(label) << "</td><td>" << Fmt("%g", s.loss_scale) << "</td><td>" << s.observations << "</td><td>"
      << s.iterations << "</td><td>" << Fmt("%.6g", s.initial_cost) << "</td><td>" << Fmt("%.6g", s.final_cost)
      << "</td><td>" << s.associations_changed << "</td></tr>\n";
  }
  o << "</table>\n</body></html>\n";
  return o.str();
}

}  // namespace reflo::refine
