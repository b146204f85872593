#!/usr/bin/env bash
# Fetches the MuJoCo 3.17.0 shared library that mujoco-rs 7.0.0 links against.
#
# The library comes from the PyPI wheel mujoco==3.17.0 (the same build the Python
# package ships). It is unpacked into .deps/mujoco/lib (ignored by git), its SHA-256
# is checked, and `libmujoco.so` is linked to it. Running it again is a no-op.
# .cargo/config.toml points MUJOCO_DYNAMIC_LINK_DIR at that folder and sets an rpath.
set -euo pipefail

MUJOCO_VERSION=3.17.0
LIB_NAME="libmujoco.so.${MUJOCO_VERSION}"
# SHA-256 of mujoco/libmujoco.so.3.17.0 inside the manylinux x86_64 wheel.
LIB_SHA256=23496b023ee80fb61ab71167e94bc649f9941710fde96b18bb8204fb332523ad

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="${root}/.deps/mujoco/lib"

have_lib() {
    [ -f "${dest}/${LIB_NAME}" ] &&
        echo "${LIB_SHA256}  ${dest}/${LIB_NAME}" | sha256sum --check --status
}

if have_lib && [ -L "${dest}/libmujoco.so" ]; then
    exit 0
fi

case "$(uname -s)-$(uname -m)" in
    Linux-x86_64) platform=manylinux_2_28_x86_64 ;;
    *) echo "setup: only Linux x86_64 is supported (found $(uname -s)-$(uname -m))" >&2; exit 1 ;;
esac

python=$(command -v python3 || true)
if [ -z "${python}" ]; then
    echo "setup: python3 with pip is needed to fetch the MuJoCo wheel (apt-get install python3-pip)" >&2
    exit 1
fi

tmp="$(mktemp -d)"
trap 'rm -rf "${tmp}"' EXIT
echo "setup: fetching mujoco==${MUJOCO_VERSION} from PyPI" >&2
"${python}" -m pip download --quiet --no-deps --only-binary=:all: \
    --platform "${platform}" --python-version 3.11 --implementation cp \
    "mujoco==${MUJOCO_VERSION}" -d "${tmp}"
wheel=$(ls "${tmp}"/mujoco-*.whl)
"${python}" -c 'import sys, zipfile; zipfile.ZipFile(sys.argv[1]).extract(sys.argv[2], sys.argv[3])' \
    "${wheel}" "mujoco/${LIB_NAME}" "${tmp}/x"

echo "${LIB_SHA256}  ${tmp}/x/mujoco/${LIB_NAME}" | sha256sum --check --status || {
    echo "setup: SHA-256 of ${LIB_NAME} from ${wheel##*/} does not match ${LIB_SHA256}" >&2
    exit 1
}
mkdir -p "${dest}"
# Install atomically: copy beside, then rename.
cp "${tmp}/x/mujoco/${LIB_NAME}" "${dest}/.${LIB_NAME}.part"
mv -f "${dest}/.${LIB_NAME}.part" "${dest}/${LIB_NAME}"
ln -sfn "${LIB_NAME}" "${dest}/libmujoco.so"
echo "setup: MuJoCo ${MUJOCO_VERSION} installed in ${dest}" >&2
