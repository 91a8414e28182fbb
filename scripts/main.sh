#!/usr/bin/env bash
# The README's main job: install what is needed, regenerate the kernels from derive/, build, verify
# the generated kernels and Jacobians, and run the simulator on the report's soft-in-plane rotor.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD=${HHC_BUILD_DIR:-build}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD" -j "$(nproc)" --target hhc-derive
cmake --build "$BUILD" --target regenerate          # derive/ + templates/ -> generated/
"$BUILD/bin/hhc-derive" --check                       # generated/ is what the model says
cmake --build "$BUILD" -j "$(nproc)"
"$BUILD/bin/hhc-verify" velocities                    # derived 4.44-4.47 vs the printed ones
"$BUILD/bin/hhc-verify" consistency                   # kernels vs GiNaC at 32 digits
"$BUILD/bin/hhc-verify" jacobians --samples 2000      # analytic Jacobians vs Ceres
# Every study the report made with its soft-in-plane rotor (`hhcsim run`, docs/cli.md): modes, flap
# and full trims over mu, trimmed responses with Floquet stability and hub loads for quasisteady and
# unsteady aerodynamics, the HHC transfer matrix and a closed loop at mu = 0.3. JSON, CSV and figures
# in out/soft_inplane/, a summary table on the terminal, progress on stderr.
OUT=${HHC_OUT_DIR:-out/soft_inplane}
"$BUILD/bin/hhcsim" run cases/soft_inplane.toml --out "$OUT"
