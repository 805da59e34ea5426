#include <random>

#include <gtest/gtest.h>

#include "reflo/live/fake_r2000.h"
#include "reflo/live/json_reader.h"

namespace reflo::live {
namespace {

TEST(JsonReaderTest, ReadsTheFieldsOfAScannerReply) {
  auto j = JsonObject::Parse(
      R"({"protocol_name":"pfsdp","version_major":1,"version_minor":3,"commands":["a","b"],)"
      R"("nested":{"x":[1,{"y":2}]},"ok":true,"none":null,"quoted":"20","error_code":0,"error_text":"success"})");
  ASSERT_TRUE(j.ok()) << j.status().message();
  EXPECT_EQ(j->GetString("protocol_name"), "pfsdp");
  double v = 0;
  ASSERT_TRUE(j->GetNumber("version_minor", &v));
  EXPECT_EQ(v, 3);
  ASSERT_TRUE(j->GetNumber("quoted", &v));
  EXPECT_EQ(v, 20);
  EXPECT_EQ(j->Find("commands")->items.size(), 2u);
  EXPECT_FALSE(j->GetNumber("none", &v));
  EXPECT_FALSE(j->GetNumber("missing", &v));
  EXPECT_EQ(j->GetString("missing", "fb"), "fb");
}

TEST(JsonReaderTest, MalformedTextIsAnErrorNotACrash) {
  for (const char* bad : {"", "[]", "{", "{\"a\"}", "{\"a\":}", "{\"a\":1,}", "{\"a\":1} x", "{\"a\":\"unterminated}",
                          "{\"a\":[1,2}", "{\"a\":tru}", "{\"a\":1e}"}) {
    EXPECT_FALSE(JsonObject::Parse(bad).ok()) << bad;
  }
  std::string deep = "{\"a\":";
  for (int i = 0; i < 100; ++i) deep += "[";
  EXPECT_FALSE(JsonObject::Parse(deep).ok());
  // Well-formed but nested beyond the bound (16): refused, not built.
  std::string nested = "{\"a\":", closing;
  for (int i = 0; i < 100000; ++i) nested += "[", closing += "]";
  EXPECT_FALSE(JsonObject::Parse(nested + closing + "}").ok());
  EXPECT_TRUE(JsonObject::Parse(R"({"a":[[[[1]]]],"b":2})").ok());
  // Random mutations of a valid reply.
  const std::string good = R"({"handle":"s1abc","port":40123,"error_code":0,"error_text":"success"})";
  std::mt19937 rng(3);
  for (int i = 0; i < 5000; ++i) {
    std::string s = good;
    for (int k = 0; k < 3; ++k) s[rng() % s.size()] = static_cast<char>(rng() % 128);
    s.resize(rng() % (s.size() + 1));
    (void)JsonObject::Parse(s);
  }
}

TEST(FaultsTest, ParsesEveryFault) {
  auto f = ParseFaults(
      "drop:0.01,reorder:0.02,bad_magic:0.03,garbage:0.04,truncate:0.001,header60,watchdog_expiry,"
      "disconnect_after:5:1.5,scan_hz:19.5,status_bits:0x1e,wrap,http_error:240");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->drop, 0.01);
  EXPECT_EQ(f->reorder, 0.02);
  EXPECT_EQ(f->bad_magic, 0.03);
  EXPECT_EQ(f->garbage, 0.04);
  EXPECT_EQ(f->truncate, 0.001);
  EXPECT_TRUE(f->header60);
  EXPECT_TRUE(f->watchdog_expiry);
  EXPECT_EQ(f->disconnect_after_s, 5.0);
  EXPECT_EQ(f->disconnect_for_s, 1.5);
  EXPECT_EQ(f->scan_hz, 19.5);
  EXPECT_EQ(f->status_bits, 0x1eu);
  EXPECT_TRUE(f->scan_number_wrap);
  EXPECT_EQ(f->http_error, 240);
  EXPECT_TRUE(ParseFaults("").ok());
}

TEST(FaultsTest, ParsesThePeriodicDisconnect) {
  auto f = ParseFaults("drop:0.01,disconnect_every:300");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->disconnect_every_s, 300.0);
  EXPECT_EQ(f->disconnect_every_for_s, 2.0);  // the default down time, as disconnect_after's
  EXPECT_EQ(f->disconnect_after_s, 0.0);      // the one-off disconnect stays off
  f = ParseFaults("disconnect_every:0.5:0");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->disconnect_every_s, 0.5);
  EXPECT_EQ(f->disconnect_every_for_s, 0.0);  // back at once
  // Both disconnects at once, each with its own down time.
  f = ParseFaults("disconnect_after:5:3,disconnect_every:300:1");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->disconnect_for_s, 3.0);
  EXPECT_EQ(f->disconnect_every_s, 300.0);
  EXPECT_EQ(f->disconnect_every_for_s, 1.0);
  EXPECT_FALSE(ParseFaults("").value().disconnect_every_s > 0);
}

TEST(FaultsTest, RejectsMalformedPeriodicDisconnects) {
  for (const char* bad : {"disconnect_every", "disconnect_every:", "disconnect_every:0", "disconnect_every:-5",
                          "disconnect_every:x", "disconnect_every:300x", "disconnect_every:nan", "disconnect_every:inf",
                          "disconnect_every:300:", "disconnect_every:300:-1", "disconnect_every:300:y",
                          "disconnect_every:300:inf", "disconnect_every:300:1:2", "disconnect_every300"}) {
    auto f = ParseFaults(bad);
    ASSERT_FALSE(f.ok()) << bad;
    EXPECT_NE(f.status().message().find("disconnect_every"), std::string::npos) << f.status().message();
  }
}

TEST(FaultsTest, RejectsBadSpecsWithAClearMessage) {
  for (const char* bad : {"drop", "drop:2", "drop:x", "nonsense", "scan_hz:0", "disconnect_after:-1",
                          "status_bits:zz", "header60:1", "http_error:"}) {
    auto f = ParseFaults(bad);
    ASSERT_FALSE(f.ok()) << bad;
    EXPECT_NE(f.status().message().find("fault"), std::string::npos) << f.status().message();
  }
}

}  // namespace
}  // namespace reflo::live
