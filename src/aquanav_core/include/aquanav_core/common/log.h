/**
 * @file log.h
 * @brief The core's one logging hook. The library never writes to stdout (the command-line tools
 * print JSON there) and never depends on ROS: it sends its messages to a process-wide sink. The
 * default sink writes warnings and errors to stderr; the command-line tools' `--verbose` lowers it
 * to debug, and the ROS nodelets (aquanav_ros::GuardedNodelet) route every message to rosconsole
 * (ROS_DEBUG / ROS_INFO / ROS_WARN / ROS_ERROR, logger `aquanav_core`).
 *
 * Thread safety: every function may be called from any thread.
 */
#pragma once

#include <functional>
#include <string>

namespace aquanav {

/// Severity of a core message.
enum class LogLevel { Debug = 0, Info = 1, Warn = 2, Error = 3 };

/// "debug", "info", "warn" or "error".
const char* toString(LogLevel level);

/// Receives one message: its level, channel (the component, e.g. "ompl", "plan") and text (one
/// line, no trailing newline).
using LogSink =
    std::function<void(LogLevel level, const std::string& channel, const std::string& message)>;

/// Installs the process-wide sink and the lowest level passed to it (lower levels are dropped
/// before any formatting). An empty sink restores the default stderr sink.
void setLogSink(LogSink sink, LogLevel min_level);

/// The default: "[aquanav CHANNEL LEVEL] text" lines on stderr from min_level up.
void useStderrLogSink(LogLevel min_level = LogLevel::Warn);

/// True if a message of this level reaches the sink; guard costly message building with it.
bool logEnabled(LogLevel level);

/// Sends one message to the sink (nothing below the minimum level).
void logMessage(LogLevel level, const std::string& channel, const std::string& message);

/// printf-style logMessage.
void logPrintf(LogLevel level, const char* channel, const char* format, ...)
    __attribute__((format(printf, 3, 4)));

}  // namespace aquanav
