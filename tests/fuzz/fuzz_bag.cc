// ROS 1 bags through the adapter (`--scans=FILE.bag`, `--odom=FILE.bag`):
// rosbag_storage parses the container, the adapter the messages. Whatever the
// bytes, the adapter returns a Status (rosbag_storage's exceptions caught),
// and every scan it returns is well formed: as many intensities as ranges,
// finite header fields, stamps that never go back.
#include <cmath>
#include <cstdlib>

#include <rosbag/bag.h>

#include "fuzz_util.h"
#include "reflo/rosbag/bag_input.h"

// Every rosbag::Bag loads its encryptor plugin through pluginlib and unloads
// it again when it goes: a dlopen, relocation, static initialisers, dlclose
// and their munmaps for each bag, the same for any input, and the allocations
// they leave behind made libFuzzer run a leak check after every input. A bag
// that lives as long as the process keeps the plugin loaded (class_loader
// counts its owners), so each input pays only for what it makes the adapter
// and rosbag_storage do.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static rosbag::Bag* const keeps_the_plugin_loaded = new rosbag::Bag();
  (void)keeps_the_plugin_loaded;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = reflo::fuzz::InputPath("in.bag");
  reflo::fuzz::WriteInput(path, data, size);
  auto reader = reflo::rosbag_input::OpenBagScans(path, "");
  if (reader.ok()) {
    reflo::Scan scan;
    double last = -INFINITY;
    for (int i = 0; i < 10000 && (*reader)->Next(&scan).ok(); ++i) {
      if (scan.ranges.size() != scan.intensities.size()) std::abort();
      if (!std::isfinite(scan.stamp) || !std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) ||
          !std::isfinite(scan.time_increment) || scan.stamp < last) {
        std::abort();
      }
      last = scan.stamp;
    }
  }
  auto odom = reflo::rosbag_input::ReadBagOdometry(path, "");
  if (odom.ok()) {
    for (size_t i = 1; i < odom->size(); ++i) {
      if ((*odom)[i].stamp < (*odom)[i - 1].stamp) std::abort();
    }
  }
  return 0;
}
