/**
 * @file guarded_nodelet.h
 * @brief Base of every AquaNav nodelet: onInit() runs the derived init() and turns any exception
 * (bad parameters, unreadable scene) into one NODELET_FATAL line, leaving the nodelet inactive
 * instead of taking the whole nodelet manager down.
 */
#pragma once

#include <nodelet/nodelet.h>

#include <exception>

namespace aquanav_ros {

class GuardedNodelet : public nodelet::Nodelet {
 protected:
  /// Builds the nodelet's component from its parameters; short, never blocks (nodelet_core #106).
  virtual void init() = 0;

 private:
  void onInit() final {
    try {
      init();
    } catch (const std::exception& e) {
      NODELET_FATAL("%s: %s", getName().c_str(), e.what());
    }
  }
};

}  // namespace aquanav_ros
