// The driver against the in-process fake scanner: protocol, transports,
// handles, watchdog, and each injected fault.
#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>

#include "live_test_util.h"
#include "reflo/live/fake_r2000.h"
#include "reflo/live/http_client.h"
#include "reflo/live/r2000_driver.h"

namespace reflo::live {
namespace {

using testing::SyntheticScan;
using testing::SyntheticSource;
using testing::WaitFor;

struct Received {
  std::mutex mu;
  std::vector<AssembledScan> scans;
  size_t size() {
    std::lock_guard<std::mutex> l(mu);
    return scans.size();
  }
};

class DriverFakeTest : public ::testing::Test {
 protected:
  // The driver may still hand a last scan to its sink while it shuts down:
  // stop it while rx_ and the log it writes into are alive.
  void TearDown() override {
    driver_.reset();
    fake_.reset();
  }
  void StartFake(FakeR2000Options o, int scans) {
    fake_ = std::make_unique<FakeR2000>(o, SyntheticSource(scans));
    ASSERT_TRUE(fake_->Start().ok());
  }
  R2000DriverOptions DriverOptions(Transport t = Transport::kTcp) {
    R2000DriverOptions d;
    d.host = "127.0.0.1";
    d.http_port = fake_->http_port();
    d.transport = t;
    d.watchdog_timeout_ms = 2000;
    d.connect_timeout_s = 1.0;
    d.reconnect_after_s = 0.3;
    d.backoff_initial_s = 0.2;
    d.backoff_max_s = 0.5;
    return d;
  }
  void Connect(const R2000DriverOptions& d) {
    auto r = R2000Driver::Connect(d, [this](LogLevel, const std::string& m) {
      std::lock_guard<std::mutex> l(log_mu_);
      log_ += m + "\n";
    }, [this](AssembledScan&& s) {
      std::lock_guard<std::mutex> l(rx_.mu);
      rx_.scans.push_back(std::move(s));
    });
    ASSERT_TRUE(r.ok()) << r.status().message();
    driver_ = std::move(*r);
  }
  // Polls the driver on this thread until `n` scans arrived or timeout.
  bool PollUntil(size_t n, double timeout_s) {
    return WaitFor([&] {
      driver_->Poll(0.02);
      return rx_.size() >= n;
    }, timeout_s);
  }
  bool LogHas(const std::string& s) {
    std::lock_guard<std::mutex> l(log_mu_);
    return log_.find(s) != std::string::npos;
  }
  std::unique_ptr<FakeR2000> fake_;
  std::unique_ptr<R2000Driver> driver_;
  Received rx_;
  std::mutex log_mu_;
  std::string log_;
};

FakeR2000Options FakeOpts(double rate) {
  FakeR2000Options o;
  o.rate = rate;
  return o;
}

void ExpectSameBeams(const AssembledScan& got, const Scan& want) {
  ASSERT_EQ(got.scan.size(), want.size());
  EXPECT_NEAR(got.scan.stamp, want.stamp, 1e-6);
  EXPECT_NEAR(got.scan.angle_min, want.angle_min, 1e-9);
  EXPECT_NEAR(got.scan.time_increment, want.time_increment, 1e-12);
  for (int k = 0; k < want.size(); ++k) {
    ASSERT_NEAR(got.scan.ranges[k], want.ranges[k], 0.0005) << k;  // mm resolution
    if (want.ranges[k] > 0) {
      ASSERT_EQ(got.scan.intensities[k], want.intensities[k]) << k;
    }
  }
}

TEST_F(DriverFakeTest, TcpStreamDeliversIdenticalScans) {
  StartFake(FakeOpts(0.0), 40);
  Connect(DriverOptions());
  ASSERT_TRUE(PollUntil(40, 10.0));
  for (int j = 0; j < 40; ++j) {
    EXPECT_FALSE(rx_.scans[j].partial);
    ExpectSameBeams(rx_.scans[j], SyntheticScan(j));
  }
  const DriverCounters c = driver_->counters();
  EXPECT_EQ(c.assembler.complete_scans, 40u);
  EXPECT_EQ(c.stream.resyncs, 0u);
  driver_->Close();
  EXPECT_TRUE(WaitFor([&] { return fake_->counters().handles_active == 0; }, 2.0));
  EXPECT_EQ(fake_->counters().handles_released, 1u);
}

TEST_F(DriverFakeTest, UdpStreamDeliversIdenticalScans) {
  FakeR2000Options o = FakeOpts(4.0);  // 4x real time: UDP has no back-pressure
  StartFake(o, 20);
  Connect(DriverOptions(Transport::kUdp));
  ASSERT_TRUE(PollUntil(20, 10.0));
  for (int j = 0; j < 20; ++j) ExpectSameBeams(rx_.scans[j], SyntheticScan(j));
  driver_->Close();
}

TEST_F(DriverFakeTest, Header60GivesTheSamePoints) {
  FakeR2000Options o = FakeOpts(0.0);
  o.faults.header60 = true;
  StartFake(o, 5);
  Connect(DriverOptions());
  ASSERT_TRUE(PollUntil(5, 10.0));
  for (int j = 0; j < 5; ++j) ExpectSameBeams(rx_.scans[j], SyntheticScan(j));
  EXPECT_EQ(rx_.scans[0].packets, 5);  // 336 points per packet: still 5
}

TEST_F(DriverFakeTest, DroppedAndReorderedPacketsGivePartialScansNeverSplices) {
  FakeR2000Options o = FakeOpts(4.0);
  o.seed = 5;
  o.faults.drop = 0.05;
  o.faults.reorder = 0.05;
  StartFake(o, 100);
  Connect(DriverOptions(Transport::kUdp));
  ASSERT_TRUE(WaitFor([&] {
    driver_->Poll(0.02);
    return fake_->counters().source_exhausted;
  }, 20.0));
  PollUntil(1000, 0.3);
  const DriverCounters c = driver_->counters();
  const FakeCounters f = fake_->counters();
  EXPECT_GT(f.packets_dropped, 0u);
  EXPECT_GT(f.packets_reordered, 0u);
  EXPECT_GT(c.assembler.partial_scans, 0u);
  EXPECT_GT(c.assembler.missing_packets, 0u);
  EXPECT_GT(c.assembler.out_of_order, 0u);
  // Every delivered beam is the beam of its own scan: no splicing.
  for (const auto& s : rx_.scans) {
    const int j = static_cast<int>(std::lround((s.scan.stamp - 1000.0) / 0.05));
    const Scan want = SyntheticScan(j);
    for (int k = 0; k < want.size(); ++k) {
      if (s.scan.ranges[k] > 0) {
        ASSERT_NEAR(s.scan.ranges[k], want.ranges[k], 0.0005);
      }
    }
  }
}

TEST_F(DriverFakeTest, BadMagicGarbageAndTcpTruncationAreSkippedAndCounted) {
  FakeR2000Options o = FakeOpts(0.0);
  o.seed = 9;
  o.faults.bad_magic = 0.02;
  o.faults.garbage = 0.02;
  o.faults.truncate = 0.005;
  StartFake(o, 150);
  Connect(DriverOptions());
  ASSERT_TRUE(WaitFor([&] {
    driver_->Poll(0.02);
    return fake_->counters().source_exhausted;
  }, 20.0));
  PollUntil(1000, 0.5);
  const DriverCounters c = driver_->counters();
  const FakeCounters f = fake_->counters();
  EXPECT_GT(f.packets_corrupted, 0u);
  EXPECT_GT(f.garbage_runs, 0u);
  EXPECT_GT(c.stream.resyncs, 0u);
  if (f.packets_truncated > 0) {
    // A TCP stream cut mid-packet: reconnect with a new handle, old one released.
    EXPECT_GE(c.handshakes, 2u);
    EXPECT_GE(c.handles_released, 1u);
  }
  EXPECT_GT(rx_.size(), 100u);
  EXPECT_LE(fake_->counters().handles_active, 1u);  // no leaked handles
}

TEST_F(DriverFakeTest, WatchdogExpiryIsDetectedAndTheSessionRebuilt) {
  FakeR2000Options o = FakeOpts(1.0);
  o.faults.watchdog_expiry = true;  // feeds of the first handle are ignored
  StartFake(o, -1);
  Connect(DriverOptions());
  // The first handle expires after 2 s; silence is noticed, a new handle is made.
  ASSERT_TRUE(WaitFor([&] {
    driver_->Poll(0.02);
    return driver_->counters().handshakes >= 2 && rx_.size() > 50;
  }, 8.0));
  const DriverCounters c = driver_->counters();
  // The expired handle's data connection closes (or falls silent): either is noticed.
  EXPECT_GE(c.silences + c.disconnects, 1u);
  EXPECT_GE(fake_->counters().handles_expired, 1u);
  EXPECT_TRUE(LogHas("scanner link lost"));
  EXPECT_GT(c.watchdog_feeds, 0u);  // the feeder ran (from its own thread)
  const size_t before = rx_.size();
  ASSERT_TRUE(PollUntil(before + 20, 3.0));  // streaming again
}

TEST_F(DriverFakeTest, DisconnectAndReconnectWithBackoffLeaksNoHandle) {
  FakeR2000Options o = FakeOpts(1.0);
  o.faults.disconnect_after_s = 0.5;
  o.faults.disconnect_for_s = 1.0;
  StartFake(o, -1);
  Connect(DriverOptions());
  ASSERT_TRUE(WaitFor([&] {
    driver_->Poll(0.02);
    return driver_->counters().handshakes >= 2 && driver_->state() == LinkState::kStreaming;
  }, 10.0));
  const DriverCounters c = driver_->counters();
  EXPECT_GE(c.failed_handshakes, 1u);  // refused while the scanner was away
  EXPECT_EQ(fake_->counters().disconnects, 1u);
  const size_t before = rx_.size();
  ASSERT_TRUE(PollUntil(before + 10, 3.0));
  EXPECT_EQ(fake_->counters().handles_active, 1u);
}

TEST_F(DriverFakeTest, StatusFlagsAreDecodedAndNewSettingsRereadsParameters) {
  FakeR2000Options o = FakeOpts(0.0);
  o.faults.status_bits = (1u << 2) | (1u << 4) | (1u << 30);
  StartFake(o, 30);
  Connect(DriverOptions());
  ASSERT_TRUE(PollUntil(30, 10.0));
  DriverCounters c = driver_->counters();
  EXPECT_EQ(c.flag_defect_scans, 3u);  // scans 5, 15, 25
  EXPECT_EQ(c.skipped_packet_flags, 3u);
  EXPECT_TRUE(LogHas("device_defect"));
  EXPECT_EQ(rx_.scans[5].status_flags & (1u << 2), 1u << 2);
}

TEST_F(DriverFakeTest, MidRunParameterChangeAdaptsThePointCount) {
  StartFake(FakeOpts(2.0), -1);
  Connect(DriverOptions());
  ASSERT_TRUE(PollUntil(5, 5.0));
  R2000HttpClient http({"127.0.0.1", fake_->http_port(), 1.0, 1.0});
  ASSERT_TRUE(http.Command("set_parameter", {{"samples_per_scan", "720"}}).ok());
  ASSERT_TRUE(WaitFor([&] {
    driver_->Poll(0.02);
    std::lock_guard<std::mutex> l(rx_.mu);
    return !rx_.scans.empty() && rx_.scans.back().num_points_scan == 720;
  }, 5.0));
  EXPECT_GE(driver_->counters().parameter_rereads, 1u);
  EXPECT_EQ(driver_->info().samples_per_scan, 720);
}

TEST_F(DriverFakeTest, FasterScanRateIsReportedAndFollowed) {
  FakeR2000Options o = FakeOpts(1.0);
  o.faults.scan_hz = 25.0;
  StartFake(o, -1);
  Connect(DriverOptions());
  ASSERT_TRUE(PollUntil(10, 5.0));
  EXPECT_NEAR(rx_.scans.back().scan_frequency_hz, 25.0, 1e-9);
  EXPECT_NEAR(rx_.scans.back().scan.time_increment, 1.0 / (1440 * 25.0), 1e-12);
  EXPECT_GT(driver_->counters().frequency_mismatches, 0u);
  EXPECT_TRUE(LogHas("differs from the parameter"));
}

TEST_F(DriverFakeTest, UnreachableScannerIsUnavailable) {
  R2000DriverOptions d;
  d.host = "127.0.0.1";
  d.http_port = 1;  // nothing listens there
  d.connect_timeout_s = 1.0;
  auto r = R2000Driver::Connect(d, nullptr, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(r.status().message().find("not reachable"), std::string::npos) << r.status().message();
}

TEST_F(DriverFakeTest, HandleRefusedWith240IsAClearError) {
  FakeR2000Options o = FakeOpts(0.0);
  o.faults.http_error = 240;
  StartFake(o, 1);
  auto r = R2000Driver::Connect(DriverOptions(), nullptr, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("error 240 (resource in use)"), std::string::npos) << r.status().message();
}

// The fake's HTTP side on its own: error codes and statuses of section 1.
TEST_F(DriverFakeTest, FakeHttpCommandTable) {
  StartFake(FakeOpts(0.0), 1);
  R2000HttpClient http({"127.0.0.1", fake_->http_port(), 1.0, 1.0});
  int code = -1;
  EXPECT_TRUE(http.Command("get_parameter", {{"list", "scan_frequency;samples_per_scan;"}}).ok());
  EXPECT_FALSE(http.Command("get_parameter", {{"list", "nope"}}, &code).ok());
  EXPECT_EQ(code, 110);
  EXPECT_FALSE(http.Command("set_parameter", {{"serial", "x"}}, &code).ok());
  EXPECT_EQ(code, 220);
  EXPECT_FALSE(http.Command("set_parameter", {{"samples_per_scan", "8400"}}, &code).ok());  // 8400 @ 20 Hz
  EXPECT_EQ(code, 210);
  EXPECT_FALSE(http.Command("start_scanoutput", {{"handle", "bogus"}}, &code).ok());
  EXPECT_EQ(code, 120);
  EXPECT_FALSE(http.Command("request_handle_udp", {{"address", "10.0.0.1"}, {"port", "5000"}}, &code).ok());
  EXPECT_EQ(code, 200);  // never a non-loopback destination
  auto unknown = http.Command("no_such_command");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("HTTP status 404"), std::string::npos);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(http.Command("request_handle_tcp").ok());
  EXPECT_FALSE(http.Command("request_handle_tcp", {}, &code).ok());
  EXPECT_EQ(code, 240);  // connection limit
  EXPECT_EQ(fake_->counters().handles_active, 3u);
}

}  // namespace
}  // namespace reflo::live
