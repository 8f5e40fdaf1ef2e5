/**
 * @file cloud_io.cpp
 * @brief Point-cloud loading for `type: cloud` obstacles with PCL's io module (PCD, PLY).
 */
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "scene_io.h"

namespace aquanav {
namespace scene_io {

std::vector<Eigen::Vector3d> loadCloud(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".pcd" && ext != ".ply") {
    throw std::runtime_error("unsupported cloud format '" + ext + "' of '" + path +
                             "' (expected .pcd or .ply)");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error("cloud file '" + path + "' does not exist");
  }
  if (!std::ifstream(path).good()) {
    throw std::runtime_error("cloud file '" + path + "' is not readable");
  }
  if (std::filesystem::file_size(path, ec) == 0) {
    throw std::runtime_error("cloud file '" + path + "' is empty");
  }

  pcl::PointCloud<pcl::PointXYZ> cloud;
  int status = -1;
  // PCL's readers print their own multi-line diagnostics; the caller reports one line instead.
  const pcl::console::VERBOSITY_LEVEL previous_level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  try {
    status = (ext == ".pcd") ? pcl::io::loadPCDFile(path, cloud)
                             : pcl::io::loadPLYFile(path, cloud);
  } catch (const std::exception& e) {  // PCL throws pcl::IOException on some malformed headers
    pcl::console::setVerbosityLevel(previous_level);
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw std::runtime_error("cannot read cloud file '" + path + "': " + what);
  }
  pcl::console::setVerbosityLevel(previous_level);
  if (status < 0) {
    throw std::runtime_error("cannot read cloud file '" + path + "' (PCL " +
                             (ext == ".pcd" ? std::string("PCD") : std::string("PLY")) +
                             " reader failed)");
  }
  if (cloud.empty()) {
    throw std::runtime_error("cloud file '" + path + "' contains no points (empty or not a valid " +
                             (ext == ".pcd" ? std::string("PCD") : std::string("PLY")) + " file)");
  }
  std::vector<Eigen::Vector3d> points;
  points.reserve(cloud.size());
  for (const pcl::PointXYZ& p : cloud) {
    const Eigen::Vector3d q(p.x, p.y, p.z);
    if (q.allFinite()) points.push_back(q);
  }
  if (points.empty()) {
    throw std::runtime_error("cloud file '" + path + "' holds no finite point (" +
                             std::to_string(cloud.size()) + " points read)");
  }
  return points;
}

}  // namespace scene_io
}  // namespace aquanav
