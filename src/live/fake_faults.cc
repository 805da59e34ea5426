// Parsing of the fake scanner's --faults list.
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "reflo/live/fake_r2000.h"

namespace reflo::live {
namespace {

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

bool ToDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return *end == '\0' && *v == *v;
}

}  // namespace

StatusOr<FakeFaults> ParseFaults(const std::string& spec) {
  FakeFaults f;
  if (spec.empty()) return f;
  for (const std::string& item : Split(spec, ',')) {
    if (item.empty()) continue;
    const std::vector<std::string> parts = Split(item, ':');
    const std::string& name = parts[0];
    auto bad = [&](const std::string& why) {
      return Status::InvalidInput("fault '" + item + "': " + why);
    };
    auto probability = [&](double* out) -> Status {
      double v = 0;
      if (parts.size() != 2 || !ToDouble(parts[1], &v) || v < 0.0 || v > 1.0) {
        return bad("needs a probability in [0, 1], e.g. " + name + ":0.01");
      }
      *out = v;
      return Status::Ok();
    };
    // Split drops a trailing empty field: "disconnect_after:5:" would pass as "disconnect_after:5".
    if (item.back() == ':') return bad("a value is empty");
    Status s;
    if (name == "drop") {
      s = probability(&f.drop);
    } else if (name == "reorder") {
      s = probability(&f.reorder);
    } else if (name == "bad_magic") {
      s = probability(&f.bad_magic);
    } else if (name == "garbage") {
      s = probability(&f.garbage);
    } else if (name == "truncate") {
      s = probability(&f.truncate);
    } else if (name == "header60" && parts.size() == 1) {
      f.header60 = true;
    } else if (name == "watchdog_expiry" && parts.size() == 1) {
      f.watchdog_expiry = true;
    } else if (name == "wrap" && parts.size() == 1) {
      f.scan_number_wrap = true;
    } else if (name == "disconnect_after") {
      double a = 0, b = f.disconnect_for_s;
      if (parts.size() < 2 || parts.size() > 3 || !ToDouble(parts[1], &a) || a <= 0 ||
          (parts.size() == 3 && (!ToDouble(parts[2], &b) || b < 0))) {
        return bad("expected disconnect_after:SECONDS[:DOWN_SECONDS]");
      }
      f.disconnect_after_s = a;
      f.disconnect_for_s = b;
    } else if (name == "disconnect_every") {
      double a = 0, b = f.disconnect_every_for_s;
      if (parts.size() < 2 || parts.size() > 3 || !ToDouble(parts[1], &a) || !(a > 0) || std::isinf(a) ||
          (parts.size() == 3 && (!ToDouble(parts[2], &b) || b < 0 || std::isinf(b)))) {
        return bad("expected disconnect_every:SCAN_SECONDS[:DOWN_SECONDS] (scan time > 0, down time >= 0)");
      }
      f.disconnect_every_s = a;
      f.disconnect_every_for_s = b;
    } else if (name == "reboot" && parts.size() == 1) {
      f.reboot = true;
    } else if (name == "clock_jump") {
      double a = 0, j = 0;
      if (parts.size() != 3 || !ToDouble(parts[1], &a) || a <= 0 || !ToDouble(parts[2], &j) || j == 0) {
        return bad("expected clock_jump:AFTER_SECONDS:JUMP_SECONDS (jump != 0)");
      }
      f.clock_jump_after_s = a;
      f.clock_jump_s = j;
    } else if (name == "time_scale") {
      double k = 0;
      if (parts.size() != 2 || !ToDouble(parts[1], &k) || k <= 0) return bad("expected time_scale:FACTOR > 0");
      f.time_scale = k;
    } else if (name == "scan_hz") {
      double hz = 0;
      if (parts.size() != 2 || !ToDouble(parts[1], &hz) || hz < 1.0 || hz > 100.0) {
        return bad("expected scan_hz:HZ with 1 <= HZ <= 100");
      }
      f.scan_hz = hz;
    } else if (name == "status_bits") {
      if (parts.size() != 2) return bad("expected status_bits:MASK (e.g. 0x1e)");
      char* end = nullptr;
      const unsigned long v = std::strtoul(parts[1].c_str(), &end, 0);
      if (*end != '\0' || parts[1].empty() || v > 0xFFFFFFFFul) return bad("bad mask");
      f.status_bits = static_cast<uint32_t>(v);
    } else if (name == "http_error") {
      double code = 0;
      if (parts.size() != 2 || !ToDouble(parts[1], &code) || code <= 0) return bad("expected http_error:CODE");
      f.http_error = static_cast<int>(code);
    } else {
      return Status::InvalidInput("unknown fault '" + item +
                                  "' (known: drop:P, reorder:P, bad_magic:P, garbage:P, truncate:P, header60, "
                                  "watchdog_expiry, disconnect_after:S[:D], disconnect_every:S[:D], scan_hz:HZ, "
                                  "status_bits:MASK, wrap, http_error:CODE, reboot, clock_jump:S:J, time_scale:K)");
    }
    if (!s.ok()) return s;
  }
  return f;
}

}  // namespace reflo::live
