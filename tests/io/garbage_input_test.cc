// Every reader is fed random bytes and randomly damaged valid files: it must
// return a Status (never crash, hang or read out of bounds - run under ASan),
// and an error must be the one-line "FILE..." form.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "reflo/io/map_io.h"
#include "reflo/io/mount_io.h"
#include "reflo/io/odometry_csv.h"
#include "reflo/io/pose_csv.h"
#include "reflo/io/scan_log.h"
#include "test_util.h"

namespace reflo {
namespace {

using testing::TempDir;
using testing::WriteText;

const char* const kValid[] = {
    "# reflo-scans 1\n1.0 -3.14 0.1 0.001 3 1.5 0 nan 10 20 30\n2.0 -3.14 0.1 0.001 1 2.5 40\n",
    "#File type: data_capture\n-3.1416\t696\t324\n-3.13724\t672\t332\n-3.1416\t600\t300\n",
    "-180\t763\t399\n-179.75\t785\t392\n-180\t700\t300\n",
    "# reflo-map 1\nframe: map\nreflectors:\n  - {id: 1, x: 1, y: 2}\n  - {id: 2, x: 3, y: 4, init: true}\n"
    "  - {id: 3, x: 5, y: 6, radius: 0.05}\n",
    "#File type: reflector_map\n1\t1338\t-1666\n2\t8510\t-1728\n3\t13280\t-1803\n",
    "1 1338 -1666 1 0 80 0\n2 8510 -1728 1 0 80 0\n3 13280 -1803 1 0 80 0\n",
    "# reflo-mount 1\nlidar_in_vehicle: {x: 0.5, y: 0, yaw: 0}\nsigma: {x: 0.001, y: 0.001, yaw: 0.0002}\n",
    "stamp,x,y,theta,status,rms,matched,host_stamp,reason\n1.0,1,2,0.1,1,0.002,5,3.5,\n"
    "2.0,1,2,0.1,4,0.002,0,4.5,no_association\n",
    "stamp,v,omega\n1.0,1.2,0.05\n1.01,1.2,0.05\n",
};

// Runs the reader that a file of this kind goes to; returns its status.
Status ReadAny(const std::string& path, int kind) {
  switch (kind) {
    case 0:
    case 1:
    case 2: {
      auto reader = ScanReader::Open(path);
      if (!reader.ok()) return reader.status();
      Scan scan;
      Status s;
      for (int i = 0; i < 10000 && (s = (*reader)->Next(&scan)).ok(); ++i) {
        EXPECT_EQ(scan.ranges.size(), scan.intensities.size());
      }
      return s.code() == StatusCode::kEndOfData ? Status::Ok() : s;
    }
    case 3:
    case 4:
    case 5:
      return ReadMap(path).status();
    case 6:
      return ReadMount(path).status();
    case 7:
      return ReadPoseCsv(path).status();
    default:
      return ReadOdometry(path).status();
  }
}

const char* const kExtension[] = {".log", ".log", ".log", ".yaml", ".txt", ".imk", ".yaml", ".csv", ".csv"};

TEST(GarbageInput, ValidSamplesAreAccepted) {
  TempDir dir;
  for (int kind = 0; kind < 9; ++kind) {
    const std::string path =
        WriteText(dir.File("valid" + std::to_string(kind) + kExtension[kind]), kValid[kind]);
    const Status s = ReadAny(path, kind);
    EXPECT_TRUE(s.ok()) << kind << ": " << s.message();
  }
}

TEST(GarbageInput, DamagedAndRandomFilesNeverCrash) {
  TempDir dir;
  std::mt19937 rng(20261213);
  const std::string alphabet = "0123456789.-+eE \t\n\r#,:{}[]nainfxXyY;\"'\\";
  int rejected = 0, total = 0;
  for (int kind = 0; kind < 9; ++kind) {
    const std::string path = dir.File(std::string("f") + kExtension[kind]);
    for (int trial = 0; trial < 300; ++trial) {
      std::string text = kValid[kind];
      const int mode = trial % 3;
      if (mode == 0) {  // flip a few characters
        for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k) {
          text[rng() % text.size()] = alphabet[rng() % alphabet.size()];
        }
      } else if (mode == 1) {  // cut, or insert a random snippet
        const size_t at = rng() % text.size();
        if (rng() % 2) {
          text.resize(at);
        } else {
          std::string snippet;
          for (int k = 0; k < 1 + static_cast<int>(rng() % 12); ++k)
            snippet += alphabet[rng() % alphabet.size()];
          text.insert(at, snippet);
        }
      } else {  // raw bytes, NULs included
        text.resize(1 + rng() % 512);
        for (char& c : text) c = static_cast<char>(rng() % 256);
      }
      // Unlink first: rewriting a file in place by truncation makes ext4 flush
      // it on close (auto_da_alloc), which made this test 50x slower.
      std::remove(path.c_str());
      WriteText(path, text);
      const Status s = ReadAny(path, kind);
      ++total;
      if (!s.ok()) {
        ++rejected;
        EXPECT_EQ(s.message().rfind(path, 0), 0u) << s.message();
        EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
        EXPECT_NE(s.code(), StatusCode::kInternal) << s.message();
      }
    }
  }
  // Most damaged files must be refused, not silently accepted (measured: 2,453
  // of 2,700 = 91%; a flipped digit inside a number is often still valid).
  // Bound: half, a wide margin that still fails a reader that accepts anything.
  std::printf("rejected %d of %d damaged files\n", rejected, total);
  EXPECT_GT(rejected, total / 2);
}

}  // namespace
}  // namespace reflo
