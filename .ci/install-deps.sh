#!/usr/bin/env bash
# Installs the Debian packages lfo needs, only those that are missing.
# Idempotent and non-interactive: `apt-get update` runs at most once, and only when
# something has to be installed. Needs root (or sudo) on Debian 12.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libsundials-dev      # CVODE (libmodel ODEs)
  libgsl-dev           # nonlinear least squares, fits
  libeigen3-dev        # small dense linear algebra
  libfftw3-dev         # spectra
  libboost-dev         # Boost.Odeint (headers)
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev     # bench/
  libcli11-dev         # command lines
  libtomlplusplus-dev  # config files
  nlohmann-json3-dev   # JSON output
  libhdf5-dev          # run folder
  python3-numpy python3-matplotlib python3-h5py   # data/studies/*.py: reports and figures (tested)
  pybind11-dev python3-dev python3-pytest          # import lfo (python/) and its tests
  python3-pandas python3-tqdm                      # lfo.fit as a DataFrame, progress bars (optional at run time)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "lfo: installing missing Debian packages: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
