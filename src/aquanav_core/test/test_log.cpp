// The core's logging hook (common/log.h): levels, the sink, thread safety of replacement.
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "aquanav_core/common/log.h"

namespace aquanav {
namespace {

struct Record {
  LogLevel level;
  std::string channel, message;
};

class LogHook : public ::testing::Test {
 protected:
  void TearDown() override { useStderrLogSink(); }
};

TEST_F(LogHook, SinkReceivesMessagesFromItsLevelUp) {
  std::vector<Record> got;
  setLogSink([&](LogLevel l, const std::string& c, const std::string& m) { got.push_back({l, c, m}); },
             LogLevel::Info);
  EXPECT_FALSE(logEnabled(LogLevel::Debug));
  EXPECT_TRUE(logEnabled(LogLevel::Info));
  logMessage(LogLevel::Debug, "plan", "dropped");
  logMessage(LogLevel::Info, "plan", "kept");
  logPrintf(LogLevel::Error, "sqp", "iteration %d of %s", 3, "60");
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].level, LogLevel::Info);
  EXPECT_EQ(got[0].channel, "plan");
  EXPECT_EQ(got[0].message, "kept");
  EXPECT_EQ(got[1].level, LogLevel::Error);
  EXPECT_EQ(got[1].channel, "sqp");
  EXPECT_EQ(got[1].message, "iteration 3 of 60");
}

TEST_F(LogHook, DefaultSinkWritesWarningsToStderrOnly) {
  useStderrLogSink();
  EXPECT_FALSE(logEnabled(LogLevel::Info));
  EXPECT_TRUE(logEnabled(LogLevel::Warn));
  ::testing::internal::CaptureStderr();
  logMessage(LogLevel::Info, "ompl", "quiet");
  logMessage(LogLevel::Warn, "ompl", "loud");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "[aquanav ompl warn] loud\n");
  EXPECT_STREQ(toString(LogLevel::Debug), "debug");
}

TEST_F(LogHook, ReplacingTheSinkWhileOtherThreadsLogIsSafe) {
  std::atomic<int> count{0};
  auto counting = [&](LogLevel, const std::string&, const std::string&) { ++count; };
  setLogSink(counting, LogLevel::Debug);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([] {
      for (int i = 0; i < 2000; ++i) logPrintf(LogLevel::Debug, "t", "%d", i);
    });
  }
  for (int i = 0; i < 200; ++i) setLogSink(counting, LogLevel::Debug);
  for (auto& th : threads) th.join();
  EXPECT_EQ(count.load(), 8000);
}

}  // namespace
}  // namespace aquanav
