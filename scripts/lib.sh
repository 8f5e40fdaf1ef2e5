# shellcheck shell=bash
# Common set-up for AquaNav's scripts: repo root, environment, dependency install, build.
# Sourced by scripts/demo, scripts/test and the command wrappers; not meant to be run.

AQUANAV_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export AQUANAV_ROOT
# Debian's ROS 1 lives in /usr/bin/python3; another python3 may shadow it.
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:${PATH}"
export DEBIAN_FRONTEND=noninteractive

# Debian packages the workspace needs (build, run, test, view). Keep in sync with the README.
AQUANAV_DEBS=(
  ros-base-dev catkin catkin-tools rosbash librostest-dev python3-rostest librosbag-dev
  python3-rosbag python3-rospy libnodeletlib-dev libnodeletlib-tools pluginlib-dev
  python3-nav-msgs python3-sensor-msgs python3-visualization-msgs python3-diagnostic-msgs
  libtf2-ros-dev python3-tf2-ros libtf2-eigen-dev libtf2-geometry-msgs-dev libtf2-sensor-msgs-dev
  libnav-msgs-dev libsensor-msgs-dev libvisualization-msgs-dev ros-nav-msgs ros-sensor-msgs
  ros-visualization-msgs ros-message-generation ros-message-runtime
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure libactionlib-dev
  python3-actionlib libdiagnostic-updater-dev
  libpcl-dev libpcl-conversions-dev libpcl-ros-dev libopenmpi-dev
  libompl-dev ompl-demos libfcl-dev libeigen3-dev liboctomap-dev libmrpt-dev libyaml-cpp-dev
  libassimp-dev libgtest-dev libbenchmark-dev libcereal-dev libqhull-dev nlohmann-json3-dev
  rviz xvfb x11-apps imagemagick python3-matplotlib python3-numpy python3-yaml python3-pip
  build-essential cmake curl ca-certificates
)
PROXSUITE_VERSION=0.8.0
PROXSUITE_DIR="${AQUANAV_ROOT}/.deps/proxsuite"
# DAQP (dual active-set QP solver, C, MIT licence): the optimiser's default QP solver. Its C sources
# come from the PyPI source distribution, checked against this SHA-256, and are compiled by
# aquanav_core's CMakeLists (no Python build).
DAQP_VERSION=0.11.0
DAQP_SHA256=2f27baf18d2acca14186498e651b34e0bed455627e777d3fd8ba655e7e40f920
DAQP_URL="https://files.pythonhosted.org/packages/c2/5d/6ae925a74c02e68a1356a49261dc42af98fa1cda75c16428e49cb7b1f0f9/daqp-${DAQP_VERSION}.tar.gz"
DAQP_DIR="${AQUANAV_ROOT}/.deps/daqp"

aquanav_log() { echo "[aquanav] $*" >&2; }

# Installs missing Debian packages (apt-get, non-interactive), the ProxSuite headers and DAQP's
# C sources.
aquanav_install() {
  local missing=()
  local pkg
  for pkg in "${AQUANAV_DEBS[@]}" ${AQUANAV_EXTRA_DEBS:-}; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$pkg")
    fi
  done
  if ((${#missing[@]})); then
    aquanav_log "installing ${#missing[@]} Debian packages: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq >&2 || { aquanav_log "apt-get update failed"; return 1; }
    $sudo apt-get install -y --no-install-recommends "${missing[@]}" >&2 ||
      { aquanav_log "apt-get install failed"; return 1; }
  fi
  if [ ! -f "${PROXSUITE_DIR}/cmeel.prefix/lib/cmake/proxsuite/proxsuiteConfig.cmake" ]; then
    aquanav_log "installing ProxSuite ${PROXSUITE_VERSION} headers into ${PROXSUITE_DIR}"
    local tmp
    tmp="$(mktemp -d)"
    # Only the wheel's headers and CMake config are used (header-only ProxQP); unpack it rather
    # than installing it into an interpreter, so any python3 with pip will do.
    local py
    for py in /usr/bin/python3 python3; do
      if "$py" -m pip --version >/dev/null 2>&1 &&
        "$py" -m pip download -q --no-deps --only-binary=:all: -d "$tmp" \
          "proxsuite==${PROXSUITE_VERSION}" >&2; then
        break
      fi
    done
    local wheel
    wheel="$(ls "$tmp"/proxsuite-*.whl 2>/dev/null | head -n 1)"
    if [ -z "$wheel" ]; then
      aquanav_log "could not download proxsuite==${PROXSUITE_VERSION} from PyPI"
      rm -rf "$tmp"
      return 1
    fi
    rm -rf "${PROXSUITE_DIR}"
    mkdir -p "${PROXSUITE_DIR}"
    /usr/bin/python3 -m zipfile -e "$wheel" "${PROXSUITE_DIR}" || return 1
    rm -rf "$tmp"
  fi
  if [ ! -f "${DAQP_DIR}/csrc/src/api.c" ]; then
    aquanav_log "installing DAQP ${DAQP_VERSION} C sources into ${DAQP_DIR}"
    local tmp_daqp
    tmp_daqp="$(mktemp -d)"
    if ! curl -fsSL --retry 3 -o "${tmp_daqp}/daqp.tar.gz" "${DAQP_URL}"; then
      aquanav_log "could not download ${DAQP_URL}"
      rm -rf "$tmp_daqp"
      return 1
    fi
    if ! echo "${DAQP_SHA256}  ${tmp_daqp}/daqp.tar.gz" | sha256sum -c --quiet - >&2; then
      aquanav_log "daqp-${DAQP_VERSION}.tar.gz: SHA-256 mismatch (expected ${DAQP_SHA256})"
      rm -rf "$tmp_daqp"
      return 1
    fi
    rm -rf "${DAQP_DIR}"
    mkdir -p "${DAQP_DIR}"
    tar -xzf "${tmp_daqp}/daqp.tar.gz" -C "${DAQP_DIR}" --strip-components=1 || return 1
    rm -rf "$tmp_daqp"
  fi
}

# Builds the workspace with catkin_tools (profile .catkin_tools/profiles/default).
aquanav_build() {
  cd "${AQUANAV_ROOT}" || return 1
  [ -d .catkin_tools ] || mkdir -p .catkin_tools
  aquanav_log "catkin build ($(nproc) cores)"
  catkin build --no-status --summarize "$@" >&2 || { aquanav_log "build failed (see logs/)"; return 1; }
}

aquanav_source() {
  # shellcheck disable=SC1091
  set +u
  source "${AQUANAV_ROOT}/devel/setup.bash"
}

# Path of a core command-line tool in the devel space, or exits 2 with a clear message.
aquanav_core_bin() {
  local bin="${AQUANAV_ROOT}/devel/lib/aquanav_core/$1"
  if [ ! -x "$bin" ]; then
    echo "aquanav: $1 is not built; run scripts/demo (installs and builds) first" >&2
    exit 2
  fi
  echo "$bin"
}
