#!/usr/bin/env bash
# The Python side of gaitlab: `scripts/python.sh setup` creates the project's own
# virtual environment (.venv, ignored by git) with python/requirements.txt, copies
# MuJoCo, the gaitlab program, the robots, presets and terrains into the package, builds the extension with
# maturin into a wheel and installs it; `scripts/python.sh test` does that, then runs
# pytest on python/tests. PROFILE=release builds the extension optimised (the
# benchmarks); the tests use the debug build, which shares cargo test's.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${root}/.venv"
py="${venv}/bin/python"
action="${1:-test}"

if [ ! -x "${py}" ]; then
    echo "python: creating ${venv}" >&2
    python3 -m venv "${venv}"
fi
stamp="${venv}/.requirements.sha256"
want="$(sha256sum "${root}/python/requirements.txt" | cut -d' ' -f1)"
if [ "$(cat "${stamp}" 2>/dev/null || true)" != "${want}" ]; then
    echo "python: installing python/requirements.txt into ${venv}" >&2
    "${py}" -m pip install --quiet --disable-pip-version-check -r "${root}/python/requirements.txt"
    echo "${want}" > "${stamp}"
fi

profile=()
bin_dir=debug
if [ "${PROFILE:-debug}" = release ]; then
    profile=(--release)
    bin_dir=release
fi
# The gaitlab program, which sweeps run (cargo test has built the debug one).
(cd "${root}" && cargo build --quiet "${profile[@]}" -p gaitlab)

# What the wheel carries beside the extension (python/pyproject.toml: include).
pkg="${root}/python/gaitlab"
rm -rf "${pkg}/lib" "${pkg}/data" "${pkg}/bin"
mkdir -p "${pkg}/lib" "${pkg}/data" "${pkg}/bin"
cp "${root}/.deps/mujoco/lib/libmujoco.so.3.17.0" "${pkg}/lib/"
cp -R "${root}/robots" "${root}/presets" "${root}/terrains" "${pkg}/data/"
cp "${root}/target/${bin_dir}/gaitlab" "${pkg}/bin/"
wheels="${root}/target/wheels"
rm -f "${wheels}"/gaitlab-*.whl
(cd "${root}/python" && PYO3_PYTHON="${py}" "${venv}/bin/maturin" build --quiet "${profile[@]}" \
    --interpreter "${py}" --compatibility linux --auditwheel skip --out "${wheels}")
"${py}" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "${wheels}"/gaitlab-*.whl
echo "python: gaitlab installed into ${venv} from $(ls "${wheels}"/gaitlab-*.whl)" >&2

case "${action}" in
    setup) ;;
    test) cd "${root}" && "${py}" -m pytest -q python/tests ;;
    *) echo "usage: scripts/python.sh [setup|test]" >&2; exit 2 ;;
esac
