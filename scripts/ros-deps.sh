#!/usr/bin/env bash
# Install the Debian ROS 1 packages the ros1 robot backend and `errandbot sim-ros` need.
#
# Idempotent: nothing is done when every package is installed already. Otherwise it runs
# `apt-get update` once and installs the missing ones (through sudo when not root).
# Debian 12 ships ROS 1 (Noetic-era) as plain Debian packages: rosmaster comes with ros-core,
# rospy/actionlib and the message modules are pure Python under /usr/lib/python3/dist-packages.
set -euo pipefail

PACKAGES=(
  ros-core
  python3-rospy
  python3-rosmaster
  python3-actionlib
  python3-actionlib-msgs
  python3-move-base-msgs
  python3-geometry-msgs
  python3-sensor-msgs
  python3-std-msgs
  python3-std-srvs
  python3-genpy
  python3-genmsg
)

if ! command -v dpkg-query >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
  echo "ros-deps: this script needs a Debian system (dpkg-query and apt-get)" >&2
  exit 1
fi

missing=()
for pkg in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$pkg")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "ros-deps: all ${#PACKAGES[@]} ROS 1 packages are installed"
  exit 0
fi

SUDO=()
if [[ "$(id -u)" -ne 0 ]]; then
  if ! command -v sudo >/dev/null 2>&1; then
    echo "ros-deps: not root and no sudo; install as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
  SUDO=(sudo)
fi

echo "ros-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -qq
"${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "ros-deps: done"
