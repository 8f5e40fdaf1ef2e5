/**
 * @file guarded_nodelet.h
 * @brief Base of every AquaNav nodelet: onInit() runs the derived init() and turns any exception
 * (bad parameters, unreadable scene) into one NODELET_FATAL line, leaving the nodelet inactive
 * instead of taking the whole nodelet manager down.
 */
#pragma once

#include <nodelet/nodelet.h>
#include <ros/console.h>

#include <exception>
#include <mutex>
#include <string>

#include "aquanav_core/common/log.h"

namespace aquanav_ros {

class GuardedNodelet : public nodelet::Nodelet {
 protected:
  /// Builds the nodelet's component from its parameters; short, never blocks (nodelet_core #106).
  virtual void init() = 0;

 private:
  void onInit() final {
    routeCoreLogToRosconsole();
    try {
      init();
    } catch (const std::exception& e) {
      NODELET_FATAL("%s: %s", getName().c_str(), e.what());
    }
  }

  /// The core's log hook (aquanav_core/common/log.h) goes to rosconsole, logger
  /// `ros.aquanav_ros.aquanav_core`; its debug messages are built only when that logger is at
  /// debug level as the first nodelet starts (e.g. ROSCONSOLE_CONFIG_FILE).
  static void routeCoreLogToRosconsole() {
    static std::once_flag once;
    std::call_once(once, [] {
      // rosconsole's own level check, as its ROS_DEBUG_NAMED macro does it.
      ROSCONSOLE_DEFINE_LOCATION(true, ::ros::console::levels::Debug,
                                 ROSCONSOLE_NAME_PREFIX ".aquanav_core");
      const bool debug = __rosconsole_define_location__enabled;
      aquanav::setLogSink(
          [](aquanav::LogLevel level, const std::string& channel, const std::string& message) {
            switch (level) {
              case aquanav::LogLevel::Debug:
                ROS_DEBUG_NAMED("aquanav_core", "[%s] %s", channel.c_str(), message.c_str());
                break;
              case aquanav::LogLevel::Info:
                ROS_INFO_NAMED("aquanav_core", "[%s] %s", channel.c_str(), message.c_str());
                break;
              case aquanav::LogLevel::Warn:
                ROS_WARN_NAMED("aquanav_core", "[%s] %s", channel.c_str(), message.c_str());
                break;
              case aquanav::LogLevel::Error:
                ROS_ERROR_NAMED("aquanav_core", "[%s] %s", channel.c_str(), message.c_str());
                break;
            }
          },
          debug ? aquanav::LogLevel::Debug : aquanav::LogLevel::Info);
    });
  }
};

}  // namespace aquanav_ros
