#!/usr/bin/env bash
# Installs gaitlab into a prefix: `scripts/install.sh PREFIX [BINARY]`
# (`make install PREFIX=DIR` builds the release binary and calls this).
#
#   PREFIX/bin/gaitlab                   the program
#   PREFIX/lib/libmujoco.so.3.17.0       MuJoCo (the program's rpath holds $ORIGIN/../lib)
#   PREFIX/share/gaitlab/{robots,presets,terrains}  the data it finds beside itself
#
# Each file is copied beside its place and renamed into it, so an
# interrupted install leaves the previous one whole. Nothing outside PREFIX
# is touched.
set -euo pipefail

if [ $# -lt 1 ] || [ $# -gt 2 ] || [ -z "$1" ]; then
    echo "usage: scripts/install.sh PREFIX [BINARY]" >&2
    exit 2
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="$1"
binary="${2:-${root}/target/release/gaitlab}"
lib_name=libmujoco.so.3.17.0
lib="${root}/.deps/mujoco/lib/${lib_name}"

[ -x "${binary}" ] || { echo "install: no program at ${binary} (make install builds it)" >&2; exit 1; }
[ -f "${lib}" ] || { echo "install: no MuJoCo at ${lib} (make setup fetches it)" >&2; exit 1; }
readelf -d "${binary}" 2>/dev/null | grep -q 'ORIGIN/../lib' || {
    echo "install: ${binary} has no \$ORIGIN/../lib rpath (built outside this tree's .cargo/config.toml?)" >&2
    exit 1
}

mkdir -p "${prefix}/bin" "${prefix}/lib" "${prefix}/share/gaitlab"
prefix="$(cd "${prefix}" && pwd)"
part=".gaitlab-install.$$"
cleanup() { rm -rf "${prefix}/bin/${part}" "${prefix}/lib/${part}" "${prefix}/share/gaitlab/${part}"*; }
trap cleanup EXIT

put_file() { # put_file SOURCE DEST_DIR NAME
    cp "$1" "$2/${part}"
    mv -f "$2/${part}" "$2/$3"
}
put_file "${binary}" "${prefix}/bin" gaitlab
put_file "${lib}" "${prefix}/lib" "${lib_name}"
ln -sfn "${lib_name}" "${prefix}/lib/libmujoco.so"
for data in robots presets terrains; do
    cp -R "${root}/${data}" "${prefix}/share/gaitlab/${part}.${data}"
    rm -rf "${prefix}/share/gaitlab/${data}"
    mv "${prefix}/share/gaitlab/${part}.${data}" "${prefix}/share/gaitlab/${data}"
done

# The installed program must find all of it by itself.
env -u GAITLAB_DATA -u LD_LIBRARY_PATH "${prefix}/bin/gaitlab" info >/dev/null || {
    echo "install: ${prefix}/bin/gaitlab does not run; see: ${prefix}/bin/gaitlab info" >&2
    exit 1
}
echo "installed gaitlab into ${prefix}:"
echo "  ${prefix}/bin/gaitlab"
echo "  ${prefix}/lib/${lib_name} (and libmujoco.so)"
echo "  ${prefix}/share/gaitlab/robots, ${prefix}/share/gaitlab/presets, ${prefix}/share/gaitlab/terrains"
case ":${PATH}:" in
    *":${prefix}/bin:"*) ;;
    *) echo "add ${prefix}/bin to PATH to run it as \`gaitlab\`" ;;
esac
