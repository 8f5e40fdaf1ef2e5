#include "aquanav_core/common/log.h"

#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <memory>
#include <mutex>
#include <vector>

namespace aquanav {
namespace {

void stderrSink(LogLevel level, const std::string& channel, const std::string& message) {
  std::fprintf(stderr, "[aquanav %s %s] %s\n", channel.c_str(), toString(level), message.c_str());
}

/// The installed sink, replaced as a whole (readers take a copy of the pointer under the lock and
/// call it outside, so a sink may log or be replaced while another thread logs).
struct SinkState {
  std::mutex mutex;
  std::shared_ptr<const LogSink> sink = std::make_shared<const LogSink>(stderrSink);
  std::atomic<int> min_level{static_cast<int>(LogLevel::Warn)};
};

SinkState& state() {
  static SinkState s;
  return s;
}

}  // namespace

const char* toString(LogLevel level) {
  switch (level) {
    case LogLevel::Debug: return "debug";
    case LogLevel::Info: return "info";
    case LogLevel::Warn: return "warn";
    case LogLevel::Error: return "error";
  }
  return "unknown";
}

void setLogSink(LogSink sink, LogLevel min_level) {
  SinkState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.sink = std::make_shared<const LogSink>(sink ? std::move(sink) : LogSink(stderrSink));
  s.min_level.store(static_cast<int>(min_level));
}

void useStderrLogSink(LogLevel min_level) { setLogSink(LogSink(), min_level); }

bool logEnabled(LogLevel level) {
  return static_cast<int>(level) >= state().min_level.load(std::memory_order_relaxed);
}

void logMessage(LogLevel level, const std::string& channel, const std::string& message) {
  if (!logEnabled(level)) return;
  std::shared_ptr<const LogSink> sink;
  {
    std::lock_guard<std::mutex> lock(state().mutex);
    sink = state().sink;
  }
  size_t end = message.size();
  while (end > 0 && message[end - 1] == '\n') --end;  // sinks add their own line ends
  (*sink)(level, channel, end == message.size() ? message : message.substr(0, end));
}

void logPrintf(LogLevel level, const char* channel, const char* format, ...) {
  if (!logEnabled(level)) return;
  std::va_list args;
  va_start(args, format);
  std::va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string text;
  if (n > 0) {
    std::vector<char> buffer(static_cast<size_t>(n) + 1);
    std::vsnprintf(buffer.data(), buffer.size(), format, args);
    text.assign(buffer.data(), static_cast<size_t>(n));
  }
  va_end(args);
  logMessage(level, channel, text);
}

}  // namespace aquanav
