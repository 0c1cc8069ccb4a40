#!/usr/bin/env bash
# Builds the hmd wheel with maturin in a fresh virtual environment (maturin, numpy,
# pytest and mypy from the package index), installs it, checks the type stubs against
# the compiled module (mypy stubtest) and runs the pytest suite; then builds the source
# distribution (maturin sdist), installs it with pip into a second fresh virtual
# environment and runs the pytest suite against that install. Exits non-zero on any
# failure. Usage: bash python/ci.sh   (from anywhere; PYTHON=python3.X to choose;
# HMD_CI_SDIST=0 skips the source-distribution part, HMD_CI_SDIST=check only builds the
# source distribution and type-checks it unpacked)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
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

echo "python/ci.sh: maturin build --release"
rm -rf "$here/target/wheels-ci"
(cd "$here" && "$venv/bin/maturin" build --release --quiet --out "$here/target/wheels-ci")
wheel=$(ls "$here"/target/wheels-ci/hmd-*.whl)
"$vpy" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheel"

# Run from tests/ so that the source folder python/hmd cannot shadow the installed wheel.
cd "$here/tests"
"$vpy" -c 'import hmd, sys; print("python/ci.sh: testing", hmd.__file__); sys.exit("hmd/ source folder imported instead of the wheel" if "site-packages" not in hmd.__file__ else 0)'
# The type stubs (hmd/__init__.pyi) match the compiled module.
"$vpy" -m mypy.stubtest hmd
"$vpy" -m pytest -q -p no:cacheprovider .

if [ "${HMD_CI_SDIST:-1}" = 0 ]; then
    exit 0
fi
# The source distribution builds and installs on its own: pip unpacks it in a temporary
# folder and builds it there with maturin (fetched by pip's build isolation). Reusing
# the target folder spares recompiling the registry crates; hmd-runtime, the root
# package hmd (its library, hmd::files) and the extension are compiled again from the
# sdist's copies.
echo "python/ci.sh: maturin sdist"
rm -rf "$here/target/sdist-ci"
(cd "$here" && "$venv/bin/maturin" sdist --out "$here/target/sdist-ci")
sdist=$(ls "$here"/target/sdist-ci/hmd-*.tar.gz)
if [ "${HMD_CI_SDIST:-1}" = check ]; then
    # The archive alone is complete: unpacked in a temporary folder, its extension crate
    # and everything it depends on type-check from the archive's copies (about 150 s less
    # than the pip install and pytest below, which test the sources the wheel was built
    # and tested from above).
    unpacked=$(mktemp -d)
    tar -xzf "$sdist" -C "$unpacked"
    echo "python/ci.sh: cargo check of the unpacked source distribution"
    CARGO_TARGET_DIR="$here/target/sdist-check" cargo check --quiet \
        --manifest-path "$(ls -d "$unpacked"/hmd-*)/python/Cargo.toml"
    rm -rf "$unpacked"
    exit 0
fi
echo "python/ci.sh: pip install of the source distribution into a fresh virtual environment"
svenv="$venv-sdist"
rm -rf "$svenv"
"$py" -m venv "$svenv"
CARGO_TARGET_DIR="$here/target" "$svenv/bin/python" -m pip install --quiet \
    --disable-pip-version-check "$sdist" pytest
"$svenv/bin/python" -c 'import hmd, sys; print("python/ci.sh: testing", hmd.__file__); sys.exit("hmd/ source folder imported instead of the sdist install" if "site-packages" not in hmd.__file__ else 0)'
"$svenv/bin/python" -m pytest -q -p no:cacheprovider .
