#!/usr/bin/env bash
# Installs nadir's build and test dependencies from Debian 12 packages (needs root or sudo).
# The python3-* packages and pybind11-dev are the Python module's (docs/python.md): its headers,
# numpy, pytest, and setuptools/wheel/venv/pip for `pip install .` into a virtual environment.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  g++ cmake make ninja-build git ca-certificates \
  libeigen3-dev libsundials-dev libsuitesparse-dev libtbb-dev libspdlog-dev \
  libgtest-dev libgmock-dev googletest libbenchmark-dev libcli11-dev nlohmann-json3-dev \
  libssl-dev librsvg2-bin chromium \
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest \
  python3-setuptools python3-wheel python3-venv python3-pip >/dev/null
