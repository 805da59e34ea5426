// The live soak in small (tools/soak.sh live runs a million scans): `reflo
// run --max_scans` against `reflo fake-r2000 --loop --rate=0` with 1 % packet
// drops and disconnect_every, both binaries as the soak starts them. Three
// disconnects of scanner time in a few seconds of wall time, each followed by
// a reconnect; the pose stamps run on across the wraps and the reconnects.
#include <signal.h>

#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "run_cli_util.h"

namespace reflo::live {
namespace {

struct Fake {
  pid_t pid = -1;
  int port = 0;
  std::string dir;
};

// Starts `reflo fake-r2000 ARGS --port=0` and reads its port from stdout.
Fake StartFake(const std::vector<std::string>& args, const std::string& dir) {
  Fake f;
  f.dir = dir;
  std::vector<std::string> all = {"fake-r2000", "--port=0"};
  all.insert(all.end(), args.begin(), args.end());
  f.pid = Spawn(all, dir);
  const std::string marker = "fake-r2000: listening on 127.0.0.1:";
  testing::WaitFor([&] { return Slurp(dir + "/stdout").find(marker) != std::string::npos; }, 10.0);
  const std::string out = Slurp(dir + "/stdout");
  const size_t at = out.find(marker);
  if (at != std::string::npos) f.port = std::atoi(out.c_str() + at + marker.size());
  return f;
}

// SIGINT, then the exit summary on stderr.
Proc StopFake(const Fake& f) {
  kill(f.pid, SIGINT);
  return Wait(f.pid, f.dir, 10.0);
}

TEST(RunSoakTest, RunRecoversFromEveryDisconnectOfALoopingFakeAndStopsAtItsCount) {
  const std::string dir = TempDir("soak");
  const std::string sim = Simulate(dir, 200);  // a 10 s lap: 11 laps for 2300 scans
  const std::string fake_dir = dir + "/fake";
  ASSERT_EQ(system(("mkdir -p " + fake_dir).c_str()), 0);
  // Away every 35 s of scanner time (about 693 scans: the log misses 1 % of
  // them), for 0.2 s of wall time: 3 in 2300 scans. The fake serves up to
  // ~260 scans more than run reads (socket buffers; measured), the fourth
  // disconnect (at ~2772) stays out of reach.
  const Fake fake = StartFake({"--scans=" + sim + "/scans.log", "--rate=0", "--loop",
                               "--faults=drop:0.01,disconnect_every:35:0.2"},
                              fake_dir);
  ASSERT_GT(fake.port, 0) << Slurp(fake_dir + "/stderr");
  const auto t0 = std::chrono::steady_clock::now();
  const Proc p = RunReflo({"run", "--scanner=127.0.0.1:" + std::to_string(fake.port), "--map=" + sim + "/map.yaml",
                           "--mount=" + sim + "/mount.yaml", "--poses_out=" + dir + "/poses.csv",
                           "--max_scans=2300", "--duration_s=50", "--stats_period_s=1"},
                          dir, 60);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Proc served = StopFake(fake);
  ASSERT_EQ(p.exit_code, 0) << p.err;
  ASSERT_EQ(served.exit_code, 0) << served.err;
  std::printf("%.1f s wall; fake: %s", wall_s, served.err.c_str());
  // Stopped by the count, not by --duration_s: exactly at it.
  EXPECT_EQ(Counter(p.err, "delivered"), 2300) << p.err;
  EXPECT_LT(wall_s, 40.0);
  // Scanner time, not wall time: 3 x 35 s served in (measured) about 2.5 s.
  EXPECT_EQ(Counter(served.err, "disconnects"), 3) << served.err;
  EXPECT_GE(Counter(served.err, "laps"), 11) << served.err;
  EXPECT_GE(Counter(served.err, "dropped"), 1) << served.err;
  // Every disconnect seen and followed by a handshake of its own.
  EXPECT_EQ(Counter(p.err, "disconnects"), 3) << p.err;
  EXPECT_EQ(Counter(p.err, "handshakes"), 4) << p.err;
  // The pose stamps never go back: not at the wraps, not across the reconnects.
  auto rows = ReadPoseCsv(OnlySegment(dir, "poses", ".csv"));
  ASSERT_TRUE(rows.ok()) << rows.status().message();
  // Cut into the stretches between the reconnects: a host-time gap of more
  // than 0.4 s (0.2 s away, the first retry 0.5 s after the loss; measured
  // gaps 0.5-0.6 s, within a stretch under 0.1 s).
  int backwards = 0;
  std::vector<int> processed(1, 0), localized(1, 0);
  for (size_t i = 0; i < rows->size(); ++i) {
    const PoseRecord& r = (*rows)[i];
    if (i > 0) {
      if (!(r.stamp > (*rows)[i - 1].stamp)) ++backwards;
      if (r.extra[0].second - (*rows)[i - 1].extra[0].second > 0.4) {
        processed.push_back(0);
        localized.push_back(0);
      }
    }
    if (r.extra[2].second != 0.0) continue;  // fate: not processed (overload, the newest scan won)
    ++processed.back();
    localized.back() += IsLocalized(r.status) ? 1 : 0;
  }
  EXPECT_EQ(backwards, 0);
  // Localized again after every reconnect. Against a fake at full speed the
  // localizer takes only the newest of each burst of scans (measured 13-40 %
  // of them processed: the vehicle jumps between them), so few per stretch,
  // and fewer the busier the machine: measured (6 runs) 14-339 localized, the
  // least in the short last stretch, but 5-40 there with four busy loops on
  // the 2 cores (8 runs), where the bound was 5; a full `ctest -j2` beside a
  // fuzzer failed this test once. A stretch that never locks again has 0:
  // bound 1.
  ASSERT_EQ(processed.size(), 4u);
  for (size_t k = 0; k < processed.size(); ++k) {
    std::printf("stretch %zu: %d processed, %d localized\n", k, processed[k], localized[k]);
    EXPECT_GE(localized[k], 1) << k;
  }
}

TEST(RunSoakTest, BadCountsAndPeriodsExitWith2) {
  const std::string dir = TempDir("soak_cli");
  const std::string sim = Simulate(dir, 5);
  Proc p = RunReflo({"run", "--scanner=127.0.0.1:1", "--map=" + sim + "/map.yaml", "--max_scans=-1"}, dir);
  EXPECT_EQ(p.exit_code, 2) << p.err;
  EXPECT_NE(p.err.find("--max_scans"), std::string::npos) << p.err;
  for (const char* faults : {"disconnect_every:0", "disconnect_every:30:-1", "disconnect_every:x"}) {
    p = RunReflo({"fake-r2000", "--scans=" + sim + "/scans.log", "--port=0", std::string("--faults=") + faults}, dir);
    EXPECT_EQ(p.exit_code, 2) << faults << ": " << p.err;
    EXPECT_NE(p.err.find("disconnect_every"), std::string::npos) << p.err;
  }
}

}  // namespace
}  // namespace reflo::live
