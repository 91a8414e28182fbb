#!/usr/bin/env bash
# Installs every Debian 12 package the build, the tests, the benchmarks and the figures need.
# Run as root (CI is root); elsewhere it uses sudo when available.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
PKGS=(
  build-essential cmake ninja-build pkg-config git
  libginac-dev libcln-dev ginac-tools          # derive/, verify/
  libeigen3-dev                                # runtime linear algebra
  libsundials-dev                              # CVODE (runtime), KINSOL
  libceres-dev                                 # verify/: numerical Jacobian checks
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libfmt-dev libkainjow-mustache-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy python3-scipy   # scipy: scripts/independent/rigid_blade_unsteady.py
  gcovr                                        # scripts/fuzz_coverage.sh
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "install-deps: all ${#PKGS[@]} packages present"
