#!/usr/bin/env bash
# In a fresh virtual environment (maturin, numpy, pytest and mypy from the package
# index): builds the source distribution (maturin sdist), unpacks it in a temporary
# folder and builds the hmd wheel from that copy alone (so that the wheel under test
# proves the archive complete), installs the wheel, checks the type stubs against the
# compiled module (mypy stubtest) and runs the pytest suite; then installs the source
# distribution with pip (build isolation) into a second fresh virtual environment and
# runs the pytest suite against that install. Exits non-zero on any failure.
# Usage: bash python/ci.sh   (from anywhere; PYTHON=python3.X to choose;
# HMD_CI_SDIST=wheel stops after the wheel's tests, as CI does; HMD_CI_SDIST=0 builds
# the wheel from the source tree, without a source distribution)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
sdist_mode="${HMD_CI_SDIST:-1}"
py="${PYTHON:-python3}"
venv="${HMD_CI_VENV:-$here/target/ci-venv}"

if ! command -v "$py" >/dev/null 2>&1; then
    echo "python/ci.sh: $py not found" >&2
    exit 1
fi
# A fresh Debian has python3 without venv/ensurepip (package python3-venv).
if ! "$py" -c 'import venv, ensurepip' >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "python/ci.sh: installing python3-venv"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null
    else
        echo "python/ci.sh: $py has no venv/ensurepip; install python3-venv" >&2
        exit 1
    fi
fi

echo "python/ci.sh: virtual environment $venv ($("$py" --version))"
rm -rf "$venv"
"$py" -m venv "$venv"
vpy="$venv/bin/python"
"$vpy" -m pip install --quiet --disable-pip-version-check maturin numpy pytest mypy

# The extension reads robot files through the root package's library alone (its `cli`
# feature off): the compiler, clap and plotters are not in its build.
if cargo tree --quiet --manifest-path "$here/Cargo.toml" -e normal --prefix none \
    | grep -E '^(hmd-codegen|clap|plotters) '; then
    echo "python/ci.sh: the extension depends on the hmd command's dependencies (above)" >&2
    exit 1
fi

# The wheel is built from the unpacked source distribution, not from the tree: a file
# missing from the archive fails this build (CI once type-checked the unpacked archive in
# a second build of its own; this one build serves both). The shared target folder
# spares recompiling the registry crates between local runs.
wheels="$here/target/wheels-ci"
rm -rf "$wheels"
if [ "$sdist_mode" = 0 ]; then
    echo "python/ci.sh: maturin build --release (from the source tree)"
    (cd "$here" && "$venv/bin/maturin" build --release --quiet --out "$wheels")
else
    echo "python/ci.sh: maturin sdist"
    rm -rf "$here/target/sdist-ci"
    (cd "$here" && "$venv/bin/maturin" sdist --out "$here/target/sdist-ci")
    sdist=$(ls "$here"/target/sdist-ci/hmd-*.tar.gz)
    unpacked=$(mktemp -d)
    trap 'rm -rf "$unpacked"' EXIT
    tar -xzf "$sdist" -C "$unpacked"
    echo "python/ci.sh: maturin build --release of the unpacked source distribution"
    (cd "$(ls -d "$unpacked"/hmd-*)" && CARGO_TARGET_DIR="$here/target" \
        "$venv/bin/maturin" build --release --quiet --out "$wheels")
fi
wheel=$(ls "$wheels"/hmd-*.whl)
"$vpy" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheel"

# Run from tests/ so that the source folder python/hmd cannot shadow the installed wheel.
cd "$here/tests"
"$vpy" -c 'import hmd, sys; print("python/ci.sh: testing", hmd.__file__); sys.exit("hmd/ source folder imported instead of the wheel" if "site-packages" not in hmd.__file__ else 0)'
# The type stubs (hmd/__init__.pyi) match the compiled module.
"$vpy" -m mypy.stubtest hmd
"$vpy" -m pytest -q -p no:cacheprovider .

if [ "$sdist_mode" = 0 ] || [ "$sdist_mode" = wheel ]; then
    exit 0
fi
# The source distribution also installs through pip, which unpacks it in a temporary
# folder and builds it there with maturin (fetched by pip's build isolation). Reusing
# the target folder spares recompiling the registry crates; hmd-runtime, the root
# package hmd (its library, hmd::files) and the extension are compiled again from pip's
# copy.
echo "python/ci.sh: pip install of the source distribution into a fresh virtual environment"
svenv="$venv-sdist"
rm -rf "$svenv"
"$py" -m venv "$svenv"
CARGO_TARGET_DIR="$here/target" "$svenv/bin/python" -m pip install --quiet \
    --disable-pip-version-check "$sdist" pytest
"$svenv/bin/python" -c 'import hmd, sys; print("python/ci.sh: testing", hmd.__file__); sys.exit("hmd/ source folder imported instead of the sdist install" if "site-packages" not in hmd.__file__ else 0)'
"$svenv/bin/python" -m pytest -q -p no:cacheprovider .
